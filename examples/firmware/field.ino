// field.ino: the field controller on an Arduino with a motor shield (two L298P
// shields or one with five channels: PWM pins drive the magnets through the RC
// filters, direction pins set each magnet's polarity). The logic is controller.h,
// tested on the host; this file only binds it to the board.
// Build: field-plan --header field.h, then make (Makefile: arduino-mk, for an Uno),
// or the Arduino IDE.
#include "field.h"
#include "controller.h"

static const uint8_t pwm_pin[5] = {3, 5, 6, 9, 10};
static const uint8_t dir_pin[5] = {2, 4, 7, 8, 12};
static const uint8_t projector_pin = 13;

static void set_current(int m, int16_t mA)
{
	long duty = (long)(mA < 0 ? -mA : mA) * 255 / (long)(FIELD_IMAX_A * 1000);
	digitalWrite(dir_pin[m], mA < 0 ? LOW : HIGH);
	analogWrite(pwm_pin[m], duty > 255 ? 255 : (int)duty);
}

static void projector(int on) { digitalWrite(projector_pin, on ? HIGH : LOW); }
static void send(const uint8_t *p, int n) { Serial.write(p, n); }
static uint32_t now(void) { return millis(); }

static const struct board board = {set_current, projector, send, now};
static struct controller ctl;

void setup()
{
	for (int m = 0; m < 5; m++) {
		pinMode(pwm_pin[m], OUTPUT);
		pinMode(dir_pin[m], OUTPUT);
	}
	pinMode(projector_pin, OUTPUT);
	Serial.begin(115200);
	ctl_init(&ctl, &board);
}

void loop()
{
	while (Serial.available() > 0)
		ctl_byte(&ctl, (uint8_t)Serial.read());
	ctl_poll(&ctl);
}
