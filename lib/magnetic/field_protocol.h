/* field_protocol.h: frames of formats/field-protocol.md, for send-field and field-sim. */
#ifndef APPFAB_FIELD_PROTOCOL_H
#define APPFAB_FIELD_PROTOCOL_H

enum { FIELD_SYNC = 0xA5, FIELD_ACK = 0x5A, FIELD_SET = 1, FIELD_ZERO = 2, FIELD_PROJECTOR = 3 };

/* CRC-8, polynomial 0x07, initial 0. */
unsigned char fp_crc8(const unsigned char *p, int n);
/* Writes a frame into f (at least 5 + len bytes); returns its length. */
int fp_frame(unsigned char *f, unsigned char seq, int cmd, const unsigned char *pay, int len);

#endif
