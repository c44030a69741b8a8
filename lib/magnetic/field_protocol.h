/* field_protocol.h: frames of formats/field-protocol.md, for send-field and field-sim.
 * The controller's side (lib/magnetic/field_controller.h) spells the same numbers for
 * the firmware, which links nothing of appfab; tests/0090 runs one against the other. */
#ifndef APPFAB_FIELD_PROTOCOL_H
#define APPFAB_FIELD_PROTOCOL_H

#define FIELD_PROTOCOL_VERSION 3

enum { FIELD_SYNC = 0xA5, FIELD_ACK = 0x5A, FIELD_ANNOUNCE = 0x5B, FIELD_CALIBRATION = 0x5C };
enum { FIELD_SET = 1, FIELD_ZERO = 2, FIELD_PROJECTOR = 3, FIELD_DIRECTION = 4, FIELD_IDENTIFY = 5,
       FIELD_CALIBRATE = 6, FIELD_ARM = 7 };
enum { FIELD_OK = 0, FIELD_BADCRC = 1, FIELD_UNKNOWN = 2, FIELD_STALE = 3, FIELD_DISARMED = 4, FIELD_BUSY = 5,
       FIELD_STATUSES };
enum { FIELD_ACK_LEN = 4, FIELD_ANNOUNCE_LEN = 14, FIELD_CALIBRATION_LEN = 14 };
/* why a controller is disarmed (formats/field-protocol.md) */
enum { FIELD_TRIP_NONE = 0, FIELD_TRIP_WATCHDOG, FIELD_TRIP_OVERCURRENT, FIELD_TRIP_HEAT, FIELD_TRIP_SUPPLY,
       FIELD_TRIP_RESET, FIELD_TRIP_IDLE, FIELD_TRIPS };
#define FIELD_OHM_UNKNOWN 0xFFFF

/* What each status and each trip cause means, in words for messages. */
const char *fp_status_name(int status);
const char *fp_trip_name(int cause);

/* CRC-8, polynomial 0x07, initial 0. */
unsigned char fp_crc8(const unsigned char *p, int n);
/* Writes a frame into f (at least 5 + len bytes); returns its length. */
int fp_frame(unsigned char *f, unsigned char seq, int cmd, const unsigned char *pay, int len);

#endif
