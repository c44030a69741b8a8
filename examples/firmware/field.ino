// field.ino: the field controller on an Arduino Uno with motor-driver channels: a
// PWM pin per magnet drives it through its RC filter, a direction pin sets its
// polarity. The logic is field_controller.h (a link to lib/magnetic/), tested on
// the host; this file binds it to the board and holds the driver's limits.
// Build: field-plan --header field.h, then make (Makefile: arduino-mk, for an Uno),
// or the Arduino IDE (copy field_controller.h itself beside this file).
#include <avr/wdt.h>
#include "field.h"
#include "field_controller.h"

// The driver, in the units of the bench: a 24 V supply through each magnet and its
// filter resistor gives about 700 mA at full duty (thesis 3.5.1). Measure the loop
// resistance of your build and set it here; LIMIT_MA is the magnets' rating.
#define SUPPLY_MV 24000L
#define LOOP_OHM 34L
#define FULL_DUTY_MA (SUPPLY_MV / LOOP_OHM)
#define LIMIT_MA 700
#if LIMIT_MA > FULL_DUTY_MA
#error "LIMIT_MA is above what full duty drives: the limit would never be reached"
#endif
#if FIELD_PROTOCOL_VERSION != FC_VERSION
#error "field.h comes from a field-plan of another protocol version"
#endif
#if FIELD_PLAN_IMAX_MA > LIMIT_MA
#error "the plan's currents (FIELD_PLAN_IMAX_MA) exceed this driver's LIMIT_MA"
#endif

static const uint8_t pwm_pin[5] = {3, 5, 6, 9, 10};
static const uint8_t dir_pin[5] = {2, 4, 7, 8, 12};
// Not pin 13: the Uno's bootloader blinks it after every reset (opening the serial
// port resets the board), which would flash the UV LED. A3 stays low through a reset.
static const uint8_t projector_pin = A3;

static void set_current(void *ctx, int m, int16_t mA)
{
	(void)ctx;
	long a = mA < 0 ? -(long)mA : mA, duty = a * 255 / FULL_DUTY_MA;
	digitalWrite(dir_pin[m], mA < 0 ? LOW : HIGH);
	analogWrite(pwm_pin[m], duty > 255 ? 255 : (int)duty);
}

static void projector(void *ctx, int on) { (void)ctx; digitalWrite(projector_pin, on ? HIGH : LOW); }
static void send(void *ctx, const uint8_t *p, int n) { (void)ctx; Serial.write(p, n); }
static uint32_t now(void *ctx) { (void)ctx; return millis(); }

static const struct fc_board board = {set_current, projector, send, now, 0, LIMIT_MA, 200, field_matrix};
static struct controller ctl;

void setup()
{
	// after a watchdog reset the timer stays armed: disarm it before anything slow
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
