// field.ino: the field controller on an Arduino Uno with motor-driver channels: a
// PWM pin per magnet drives it through its RC filter, a direction pin sets its
// polarity, a shunt per magnet (through a sense amplifier) and a divider on the
// supply are read on the analogue pins. The logic is field_controller.h (a link to
// lib/magnetic/); this file binds it to the board and holds the coils' ratings.
// Build: field-plan --header field.h, then make (Makefile: arduino-mk, for an Uno),
// or the Arduino IDE (copy field_controller.h itself beside this file).
// tests/0090 builds this folder as it stands and runs the ELF on an emulated chip.
#include <avr/wdt.h>
#include "field.h"
#include "field_controller.h"

// The coils, in the units of the bench (thesis 3.5.1: about 20 ohm each, 24 V
// through the RC filter gives about 700 mA). LIMIT_MA is their rating in measured
// current, COIL_CONT_MA the current they carry for ever, COIL_TAU_S their thermal
// time constant: set all three from your coils' data sheet. The loop resistance
// is only the starting guess: send-field's handshake measures it.
#define LIMIT_MA 700
#define COIL_CONT_MA 500
#define COIL_TAU_S 120
#define LOOP_NOMINAL_DOHM 340
#define SUPPLY_MIN_MV 20000
#define SUPPLY_MAX_MV 28000
// The sense amplifier gives SENSE_MV_PER_A on the ADC per ampere in the shunt; the
// supply reaches the ADC through a divider of SUPPLY_DIVIDER to 1. ADC reference 5 V.
#define SENSE_MV_PER_A 2000L
#define SUPPLY_DIVIDER 6L
#define ADC_REF_MV 5000L
#if LIMIT_MA * FC_OVERCURRENT_PCT / 100 * SENSE_MV_PER_A / 1000 >= ADC_REF_MV
#error "the over-current trip lies beyond the ADC's range: lower SENSE_MV_PER_A"
#endif
#if SUPPLY_MAX_MV / SUPPLY_DIVIDER >= ADC_REF_MV
#error "SUPPLY_MAX_MV lies beyond the ADC's range: raise SUPPLY_DIVIDER"
#endif
#if FIELD_PROTOCOL_VERSION != FC_VERSION
#error "field.h comes from a field-plan of another protocol version"
#endif
#if FIELD_PLAN_IMAX_MA > LIMIT_MA
#error "the plan's currents (FIELD_PLAN_IMAX_MA) exceed this driver's LIMIT_MA"
#endif

static const uint8_t pwm_pin[5] = {3, 5, 6, 9, 10};
static const uint8_t dir_pin[5] = {2, 4, 7, 8, 12};
static const uint8_t sense_pin[5] = {A0, A1, A2, A3, A4};
static const uint8_t supply_pin = A5;
// Not pin 13: the Uno's bootloader blinks it after every reset (opening the serial
// port resets the board), which would flash the UV LED. Pin 11 is an input through
// a reset, held low by the driver's pull-down.
static const uint8_t projector_pin = 11;

static void set_duty(void *ctx, int m, int16_t duty)
{
	(void)ctx;
	digitalWrite(dir_pin[m], duty < 0 ? LOW : HIGH);
	analogWrite(pwm_pin[m], duty < 0 ? -duty : duty);
}

// rounded, not truncated: truncation reads every current low and every loop high
static uint16_t adc_mV(uint8_t pin) { return (uint16_t)((analogRead(pin) * ADC_REF_MV + 511) / 1023); }
static uint16_t sense(void *ctx, int m)
{
	(void)ctx;
	return (uint16_t)((adc_mV(sense_pin[m]) * 1000L + SENSE_MV_PER_A / 2) / SENSE_MV_PER_A);
}
static uint16_t supply(void *ctx) { (void)ctx; return (uint16_t)(adc_mV(supply_pin) * SUPPLY_DIVIDER); }
static void projector(void *ctx, int on) { (void)ctx; digitalWrite(projector_pin, on ? HIGH : LOW); }
static void send(void *ctx, const uint8_t *p, int n) { (void)ctx; Serial.write(p, n); }
static uint32_t now(void *ctx) { (void)ctx; return millis(); }

static struct fc_board board;
static struct controller ctl;

void setup()
{
	// after a watchdog reset the timer stays armed: disarm it before anything slow
	uint8_t cause = MCUSR;
	MCUSR = 0;
	wdt_disable();
	for (int m = 0; m < 5; m++) {
		digitalWrite(pwm_pin[m], LOW);
		pinMode(pwm_pin[m], OUTPUT);
		pinMode(dir_pin[m], OUTPUT);
	}
	digitalWrite(projector_pin, LOW);
	pinMode(projector_pin, OUTPUT);
	Serial.begin(115200);
	board.set_duty = set_duty, board.projector = projector, board.send = send, board.millis = now;
	board.sense_mA = sense, board.supply_mV = supply;
	board.limit_mA = LIMIT_MA, board.watchdog_ms = 200, board.loop_nominal_dohm = LOOP_NOMINAL_DOHM;
	board.supply_min_mV = SUPPLY_MIN_MV, board.supply_max_mV = SUPPLY_MAX_MV;
	board.cont_mA = COIL_CONT_MA, board.tau_s = COIL_TAU_S;
	board.boot_trip = cause & _BV(WDRF) ? FC_TRIP_RESET : FC_TRIP_NONE;
	board.matrix = field_matrix;
	fc_init(&ctl, &board);
	// a loop() that hangs resets the board, and a reset leaves every pin an input
	// (drivers off) until setup() has zeroed them again
	wdt_enable(WDTO_250MS);
}

void loop()
{
	wdt_reset();
	while (Serial.available() > 0)
		fc_byte(&ctl, (uint8_t)Serial.read());
	fc_poll(&ctl);
}
