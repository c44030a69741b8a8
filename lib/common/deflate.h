/* deflate.h: one deflate block (RFC 1951) from literals and matches the caller
 * found, with Huffman codes made for them (lib/common/deflate.c). */
#ifndef APPFAB_DEFLATE_H
#define APPFAB_DEFLATE_H
#include <stddef.h>

enum { DEFLATE_MATCH_MAX = 258, DEFLATE_WINDOW = 32768 };     /* bytes */

struct deflate_token {
	unsigned short ll, lx, dx;      /* literal/length symbol and its extra bits; the distance's extra bits */
	unsigned char nlx, d, ndx;      /* how many extra bits; the distance symbol (255: a literal) */
};

struct deflate_tokens {
	struct deflate_token *t;
	size_t n, cap;
	unsigned ll_freq[286], d_freq[30];
};

/* a byte as it is, or len bytes (3 to 258) copied from dist back (1 to 32768) */
void deflate_literal(struct deflate_tokens *T, unsigned char byte);
void deflate_match(struct deflate_tokens *T, int len, int dist);
/* the bytes deflate_write takes at most */
size_t deflate_bound(const struct deflate_tokens *T);
/* the tokens and an end of block as the stream's last block (dynamic codes):
 * the bytes written to out */
size_t deflate_write(const struct deflate_tokens *T, unsigned char *out);
void deflate_free(struct deflate_tokens *T);

#endif
