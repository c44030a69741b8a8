/* avr-board: the Uno of examples/firmware/field.ino, emulated by simavr: the
 * firmware's ELF, as its Makefile built it, runs on an ATmega328P at 16 MHz in real
 * time, its UART on a pseudo-terminal that send-field opens as it would the board
 * (bridged here, in the emulator's own thread: simavr's uart_pty thread aborts
 * when the host hangs up, and shares one /tmp link between emulators).
 * The coils are modelled at the pins: each magnet's current is its PWM duty (the
 * timer's compare register while the pin is connected to it, else the port level,
 * nothing while the pin is an input) times the supply over the loop's resistance,
 * signed by the direction pin. The shunts and the supply divider feed the ADC with
 * what that model gives, so the firmware measures what it drives.
 *
 * Log lines (tab-separated, emulated milliseconds first):
 *   t pins I0 I1 I2 I3 I4 UV     currents (mA) and projector at the pins, on change
 *   t announce ARMED TRIP        an announcement on the UART
 *   t refused SEQ STATUS         an acknowledgement that is not 0
 *   t rx SEQ CMD                 a frame's last byte reached the UART
 *   t reset                      the chip restarted (its reset vector ran)
 *   t exit CYCLE                 the firmware left main(): it is dead
 *   end frames N max_cycles M median_cycles K   cycles from a frame's last byte
 *                                               to its answer's first
 * Faults: --hang-at MS wedges the CPU where it stands (its instruction becomes a jump
 * to itself) until the next reset; --overcurrent-at MS makes magnet 0's shunt read
 * twice the limit; --loop-ohm and --supply-mv set the model. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <simavr/avr_adc.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>

#define F_CPU 16000000
#define SENSE_MV_PER_A 2000.0   /* field.ino's sense amplifier */
#define SUPPLY_DIVIDER 6.0
#define LIMIT_MA 700

/* ATmega328P data-space addresses of what drives the pins */
enum { PINB = 0x23, DDRB = 0x24, PORTB = 0x25, DDRD = 0x2A, PORTD = 0x2B, TCCR0A = 0x44, OCR0A = 0x47,
       OCR0B = 0x48, TCCR1A = 0x80, OCR1AL = 0x88, OCR1BL = 0x8A, TCCR2A = 0xB0, OCR2B = 0xB4 };

struct pwm { int ddr, port, bit, tccr, com_bit, ocr; };
/* Uno pins 3, 5, 6, 9, 10 (OC2B, OC0B, OC0A, OC1A, OC1B) */
static const struct pwm pwm[5] = {{DDRD, PORTD, 3, TCCR2A, 5, OCR2B}, {DDRD, PORTD, 5, TCCR0A, 5, OCR0B},
                                  {DDRD, PORTD, 6, TCCR0A, 7, OCR0A}, {DDRB, PORTB, 1, TCCR1A, 7, OCR1AL},
                                  {DDRB, PORTB, 2, TCCR1A, 5, OCR1BL}};
/* direction pins 2, 4, 7, 8, 12 */
static const struct { int port, bit; } dir[5] = {{PORTD, 2}, {PORTD, 4}, {PORTD, 7}, {PORTB, 0}, {PORTB, 4}};

static avr_t *avr;
static FILE *trace;
static volatile sig_atomic_t stop;
static double loop_ohm = 34, supply_mV = 24000;
/* frame timing: the cycle of the byte that completed a frame, and what was seen */
static int in_n, in_len, in_seq, in_cmd;
static uint64_t frame_done_cycle;
static long nframes;
static uint32_t cycles[1 << 16];
static unsigned char out_buf[16];
static int out_n;
/* the pty's master end, and the UART's flow control: simavr says XOFF when its
 * receive queue is full */
static int master = -1, xon = 1;

static void on_xon(struct avr_irq_t *irq, uint32_t v, void *param) { (void)irq, (void)v, (void)param; xon = 1; }
static void on_xoff(struct avr_irq_t *irq, uint32_t v, void *param) { (void)irq, (void)v, (void)param; xon = 0; }

static void on_term(int s) { (void)s; stop = 1; }
static double t_ms(void) { return avr->cycle * 1e3 / F_CPU; }
static int bit(int addr, int b) { return avr->data[addr] >> b & 1; }

static double duty(int m)
{
	const struct pwm *p = &pwm[m];
	if (!bit(p->ddr, p->bit))
		return 0;   /* an input: the driver's pull-down holds it off */
	if (bit(p->tccr, p->com_bit))
		return avr->data[p->ocr] / 255.0;
	return bit(p->port, p->bit);
}

static double current_mA(int m) { return duty(m) * supply_mV / loop_ohm; }

static int projector(void) { return bit(DDRB, 3) && bit(PORTB, 3); }

static void on_uart_in(struct avr_irq_t *irq, uint32_t v, void *param)
{
	(void)irq, (void)param;
	if (in_n == 0 && v != 0xA5)
		return;
	++in_n;
	if (in_n == 2)
		in_seq = (int)v;
	if (in_n == 3)
		in_cmd = (int)v;
	if (in_n == 4)
		in_len = (int)v;
	if (in_n >= 4 && in_n == 5 + in_len) {
		frame_done_cycle = avr->cycle, in_n = 0;
		fprintf(trace, "%.3f\trx\t%d\t%d\n", t_ms(), in_seq, in_cmd);
	}
	if (in_n == 4 && in_len > 20)
		in_n = 0;
}

static void on_uart_out(struct avr_irq_t *irq, uint32_t v, void *param)
{
	unsigned char b = (unsigned char)v;
	(void)irq, (void)param;
	/* nobody reading: the byte is lost, as on a real line */
	if (write(master, &b, 1) < 0)
		(void)0;
	if (out_n == 0) {
		if (v != 0x5A && v != 0x5B && v != 0x5C)
			return;
		if (frame_done_cycle && nframes < (long)(sizeof cycles / sizeof *cycles))
			cycles[nframes++] = (uint32_t)(avr->cycle - frame_done_cycle);
		frame_done_cycle = 0;
	}
	out_buf[out_n++] = (unsigned char)v;
	if (out_buf[0] == 0x5A && out_n == 4) {
		if (out_buf[2])
			fprintf(trace, "%.3f\trefused\t%u\t%u\n", t_ms(), out_buf[1], out_buf[2]);
		out_n = 0;
	} else if (out_buf[0] != 0x5A && out_n == 14) {
		if (out_buf[0] == 0x5B)
			fprintf(trace, "%.3f\tannounce\t%u\t%u\n", t_ms(), out_buf[7], out_buf[8]);
		out_n = 0;
	}
}

static int cmp_u32(const void *a, const void *b)
{
	uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
	return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
	const char *elf = NULL, *link = NULL, *logpath = NULL;
	double hang_at = -1, oc_at = -1, seconds = 1e9, last_ms = -1;
	long i0[5] = {9, 9, 9, 9, 9};
	int uv0 = -1, hang_pc = -1, k, m, st;
	uint16_t hang_saved = 0;
	elf_firmware_t fw;
	struct timespec w0;
	avr_irq_t *adc[6], *uart_in;
	int hold;

	for (k = 1; k < argc; k++) {
		if (!strcmp(argv[k], "--link") && k + 1 < argc) link = argv[++k];
		else if (!strcmp(argv[k], "--log") && k + 1 < argc) logpath = argv[++k];
		else if (!strcmp(argv[k], "--loop-ohm") && k + 1 < argc) loop_ohm = atof(argv[++k]);
		else if (!strcmp(argv[k], "--supply-mv") && k + 1 < argc) supply_mV = atof(argv[++k]);
		else if (!strcmp(argv[k], "--hang-at") && k + 1 < argc) hang_at = atof(argv[++k]);
		else if (!strcmp(argv[k], "--overcurrent-at") && k + 1 < argc) oc_at = atof(argv[++k]);
		else if (!strcmp(argv[k], "--seconds") && k + 1 < argc) seconds = atof(argv[++k]);
		else if (argv[k][0] != '-' && !elf) elf = argv[k];
		else {
			fprintf(stderr, "usage: avr-board --link PATH --log FILE [--loop-ohm R] [--supply-mv MV] "
			                "[--hang-at MS] [--overcurrent-at MS] [--seconds S] FIRMWARE.elf\n");
			return 2;
		}
	}
	if (!elf || !link || !logpath) {
		fprintf(stderr, "avr-board: FIRMWARE.elf, --link and --log are needed\n");
		return 2;
	}
	memset(&fw, 0, sizeof fw);
	if (elf_read_firmware(elf, &fw) != 0) {
		fprintf(stderr, "avr-board: %s: not a readable ELF\n", elf);
		return 1;
	}
	strcpy(fw.mmcu, "atmega328p");
	fw.frequency = F_CPU;
	avr = avr_make_mcu_by_name(fw.mmcu);
	if (!avr || avr_init(avr) != 0) {
		fprintf(stderr, "avr-board: simavr has no atmega328p\n");
		return 1;
	}
	avr_load_firmware(avr, &fw);
	avr->frequency = F_CPU;
	/* the Uno's analogue reference is AVcc, 5 V: without it every reading is 0 */
	avr->vcc = avr->avcc = avr->aref = 5000;
	trace = fopen(logpath, "w");
	if (!trace) {
		perror(logpath);
		return 1;
	}
	setvbuf(trace, NULL, _IOLBF, 0);
	master = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
	if (master < 0 || grantpt(master) < 0 || unlockpt(master) < 0) {
		perror("avr-board: posix_openpt");
		return 1;
	}
	/* a slave kept open: the master reads no hang-up between one host and the next */
	hold = open(ptsname(master), O_RDWR | O_NOCTTY);
	unlink(link);
	if (hold < 0 || symlink(ptsname(master), link) < 0) {
		perror(link);
		return 1;
	}
	{
		/* raw until a host sets the line: no echo of the board's bytes back to it */
		struct termios tio;
		if (tcgetattr(hold, &tio) == 0) {
			cfmakeraw(&tio);
			tcsetattr(hold, TCSANOW, &tio);
		}
	}
	{
		/* simavr copies a UART's output to its own stdout unless told not to */
		uint32_t f = 0;
		avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &f);
		f &= ~AVR_UART_FLAG_STDIO;
		avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &f);
	}
	uart_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), on_xon, NULL);
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), on_xoff, NULL);
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT), on_uart_in, NULL);
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), on_uart_out, NULL);
	for (k = 0; k < 6; k++)
		adc[k] = avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0 + k);
	signal(SIGTERM, on_term);
	signal(SIGINT, on_term);
	clock_gettime(CLOCK_MONOTONIC, &w0);
	fprintf(trace, "t_ms\tevent\n");
	for (;;) {
		double t;
		uint32_t pc0 = avr->pc;
		st = avr_run(avr);
		if (st == cpu_Done || st == cpu_Crashed) {
			fprintf(trace, "%.3f\texit\t%llu\n", t_ms(), (unsigned long long)avr->cycle);
			break;
		}
		if (avr->pc == 0 && pc0 != 0) {
			fprintf(trace, "%.3f\treset\n", t_ms());
			if (hang_pc >= 0) {   /* the wedge was in the running code, not in the flash */
				avr->flash[hang_pc] = (uint8_t)hang_saved, avr->flash[hang_pc + 1] = (uint8_t)(hang_saved >> 8);
				hang_pc = -1;
			}
		}
		t = t_ms();
		if (t - last_ms < 0.25)
			continue;
		last_ms = t;
		if (stop || t > seconds * 1e3)
			break;
		if (hang_at >= 0 && t >= hang_at) {
			hang_pc = (int)avr->pc;
			hang_saved = (uint16_t)(avr->flash[hang_pc] | avr->flash[hang_pc + 1] << 8);
			avr->flash[hang_pc] = 0xFF, avr->flash[hang_pc + 1] = 0xCF;   /* rjmp .-2 */
			fprintf(trace, "%.3f\thang\t0x%04x\n", t, hang_pc);
			hang_at = -1;
		}
		/* what the host wrote, a few bytes at a time as the line's baud rate would */
		for (k = 0; k < 4 && xon; k++) {
			unsigned char b;
			if (read(master, &b, 1) != 1)
				break;
			avr_raise_irq(uart_in, b);
		}
		/* the shunts and the supply, as the model has them now */
		for (m = 0; m < 5; m++) {
			double mA = current_mA(m);
			if (m == 0 && oc_at >= 0 && t >= oc_at)
				mA = 2 * LIMIT_MA;
			avr_raise_irq(adc[m], (uint32_t)(mA / 1e3 * SENSE_MV_PER_A + 0.5));
		}
		avr_raise_irq(adc[5], (uint32_t)(supply_mV / SUPPLY_DIVIDER + 0.5));
		{
			long i[5];
			int uv = projector(), changed = uv != uv0;
			for (m = 0; m < 5; m++) {
				i[m] = lround(current_mA(m)) * (bit(dir[m].port, dir[m].bit) ? 1 : -1);
				if (i[m] == 0)
					i[m] = 0;
				changed |= i[m] != i0[m];
			}
			if (changed) {
				fprintf(trace, "%.3f\tpins\t%ld\t%ld\t%ld\t%ld\t%ld\t%d\n", t, i[0], i[1], i[2], i[3], i[4], uv);
				memcpy(i0, i, sizeof i);
				uv0 = uv;
			}
		}
		/* real time: the host's 10 ms frames meet the firmware's millis() */
		{
			struct timespec w;
			double wall;
			clock_gettime(CLOCK_MONOTONIC, &w);
			wall = (w.tv_sec - w0.tv_sec) * 1e3 + (w.tv_nsec - w0.tv_nsec) / 1e6;
			if (t > wall + 1) {
				struct timespec d = {0, (long)((t - wall) * 1e6)};
				nanosleep(&d, NULL);
			}
		}
	}
	qsort(cycles, (size_t)nframes, sizeof *cycles, cmp_u32);
	fprintf(trace, "end\tframes\t%ld\tmax_cycles\t%u\tmedian_cycles\t%u\n", nframes, nframes ? cycles[nframes - 1] : 0,
	        nframes ? cycles[nframes / 2] : 0);
	close(hold);
	unlink(link);
	fclose(trace);
	return st == cpu_Done || st == cpu_Crashed ? 3 : 0;
}
