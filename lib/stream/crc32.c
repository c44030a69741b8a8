/* crc32.c: the stream's CRC-32 is zlib's (the same polynomial as PNG); zlib's
 * braided implementation measured 2.7x faster here than a slicing-by-8 table of our
 * own, and payloads are large. zlib takes uInt lengths, hence the chunks. */
#include <zlib.h>

#include "crc32.h"

uint32_t crc32_update(uint32_t crc, const void *buf, size_t n)
{
	const unsigned char *p = buf;
	uLong c = crc;
	while (n) {
		uInt k = n > (1u << 30) ? 1u << 30 : (uInt)n;
		c = crc32(c, p, k);
		p += k;
		n -= k;
	}
	return (uint32_t)c;
}
