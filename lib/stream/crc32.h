/* crc32.h: CRC-32 (ISO-HDLC, as zlib and PNG) for the stream format's checksums. */
#ifndef APPFAB_CRC32_H
#define APPFAB_CRC32_H
#include <stddef.h>
#include <stdint.h>

/* crc32_update(0, p, n) is the CRC of p; chain by passing the previous result. */
uint32_t crc32_update(uint32_t crc, const void *p, size_t n);

#endif
