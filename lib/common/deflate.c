/* deflate.c: one final deflate block (RFC 1951, BTYPE 2) from a list of
 * literals and matches: Huffman code lengths for the symbols used, at most 15
 * bits (7 for the code-length code), stored as the format's run-length coded
 * header, then the tokens. The matching is the caller's; zlib is not used. The
 * bytes depend on the tokens only. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "deflate.h"
#include "util.h"

enum { NLL = 286, ND = 30, NCL = 19 };

static int log2i(unsigned v)
{
	int l = 0;
	while (v >>= 1)
		l++;
	return l;
}

static struct deflate_token *next_token(struct deflate_tokens *T)
{
	if (T->n == T->cap)
		T->cap = T->cap ? 2 * T->cap : 4096, T->t = xreallocarray(T->t, T->cap, sizeof *T->t);
	return memset(&T->t[T->n++], 0, sizeof *T->t);
}

void deflate_literal(struct deflate_tokens *T, unsigned char byte)
{
	struct deflate_token *k = next_token(T);
	k->ll = byte, k->d = 255;
	T->ll_freq[byte]++;
}

void deflate_match(struct deflate_tokens *T, int len, int dist)
{
	struct deflate_token *k = next_token(T);
	if (len == DEFLATE_MATCH_MAX)
		k->ll = 285;
	else if (len < 11)
		k->ll = (unsigned short)(254 + len);
	else {
		int e = log2i((unsigned)len - 3) - 2, m = ((len - 3) >> e) - 4;
		k->ll = (unsigned short)(261 + 4 * e + m), k->lx = (unsigned short)(len - 3 - ((4 + m) << e));
		k->nlx = (unsigned char)e;
	}
	if (dist <= 4)
		k->d = (unsigned char)(dist - 1);
	else {
		int e = log2i((unsigned)dist - 1) - 1, m = ((dist - 1) >> e) - 2;
		k->d = (unsigned char)(2 * e + 2 + m), k->dx = (unsigned short)(dist - 1 - ((2 + m) << e));
		k->ndx = (unsigned char)e;
	}
	T->ll_freq[k->ll]++, T->d_freq[k->d]++;
}

void deflate_free(struct deflate_tokens *T)
{
	free(T->t);
	memset(T, 0, sizeof *T);
}

/* Huffman code lengths for the n symbols of freq (two or more used), none past
 * maxbits: a tree from two queues (leaves by count, then the merged nodes in the
 * order they were made), the counts halved until it fits */
static void code_lengths(const unsigned *freq, int n, int maxbits, unsigned char *len)
{
	unsigned f[NLL], w[2 * NLL];
	int sym[NLL], parent[2 * NLL], depth[2 * NLL];
	memcpy(f, freq, n * sizeof *f);
	for (;;) {
		int m = 0, maxd = 0;
		for (int i = 0; i < n; i++)
			if (f[i]) {
				int j = m++;
				for (; j > 0 && f[sym[j - 1]] > f[i]; j--)
					sym[j] = sym[j - 1];
				sym[j] = i;
			}
		for (int k = 0; k < m; k++)
			w[k] = f[sym[k]];
		for (int li = 0, ii = m, nx = m; nx < 2 * m - 1; nx++) {
			int a = li < m && (ii >= nx || w[li] <= w[ii]) ? li++ : ii++;
			int b = li < m && (ii >= nx || w[li] <= w[ii]) ? li++ : ii++;
			w[nx] = w[a] + w[b], parent[a] = parent[b] = nx;
		}
		depth[2 * m - 2] = 0;
		for (int k = 2 * m - 3; k >= 0; k--)
			depth[k] = depth[parent[k]] + 1;
		memset(len, 0, (size_t)n);
		for (int k = 0; k < m; k++)
			len[sym[k]] = (unsigned char)depth[k], maxd = depth[k] > maxd ? depth[k] : maxd;
		if (maxd <= maxbits)
			return;
		for (int i = 0; i < n; i++)
			f[i] = (f[i] + 1) / 2;
	}
}

/* a code of one symbol is no tree: give unused symbols a count of one until
 * two are used */
static void two_used(unsigned *freq, int n)
{
	int used = 0;
	for (int s = 0; s < n; s++)
		used += freq[s] > 0;
	for (int s = 0; used < 2; s++)
		if (!freq[s])
			freq[s] = 1, used++;
}

/* canonical codes from lengths (RFC 1951 3.2.2), bit-reversed: a code goes out
 * most significant bit first, the stream fills bytes from their lowest bit */
static void canonical(const unsigned char *len, int n, uint32_t *code)
{
	int count[16] = {0};
	uint32_t next[16], c = 0;
	for (int i = 0; i < n; i++)
		count[len[i]]++;
	count[0] = 0;
	for (int b = 1; b < 16; b++)
		c = (c + (uint32_t)count[b - 1]) << 1, next[b] = c;
	for (int i = 0; i < n; i++) {
		uint32_t v = len[i] ? next[len[i]]++ : 0, r = 0;
		for (int k = 0; k < len[i]; k++)
			r |= ((v >> k) & 1) << (len[i] - 1 - k);
		code[i] = r;
	}
}

struct bits {
	unsigned char *p;
	size_t n;
	uint64_t acc;
	int nacc;
};

/* n bits of v, least significant first (deflate's order for all but codes) */
static void put(struct bits *b, uint32_t v, int n)
{
	b->acc |= (uint64_t)v << b->nacc;
	b->nacc += n;
	while (b->nacc >= 8)
		b->p[b->n++] = (unsigned char)b->acc, b->acc >>= 8, b->nacc -= 8;
}

/* the literal/length and distance code lengths, run-length coded (symbols 16
 * repeat the last length 3 to 6 times, 17 and 18 give 3 to 10 and 11 to 138
 * zeros; x their extra bits), counted into clf; returns how many */
static int length_runs(const unsigned char *all, int n, unsigned char *rs, unsigned char *rx, unsigned *clf)
{
	int nr = 0;
	for (int i = 0; i < n;) {
		int v = all[i], r = 1;
		while (i + r < n && all[i + r] == v)
			r++;
		if (v == 0 && r >= 3) {
			int k = r > 138 ? 138 : r;
			rs[nr] = k <= 10 ? 17 : 18, rx[nr++] = (unsigned char)(k <= 10 ? k - 3 : k - 11), i += k;
		} else if (v != 0 && r >= 4) {
			int k = r - 1 > 6 ? 6 : r - 1;
			rs[nr] = (unsigned char)v, rx[nr++] = 0;
			rs[nr] = 16, rx[nr++] = (unsigned char)(k - 3), i += 1 + k;
		} else
			rs[nr] = (unsigned char)v, rx[nr++] = 0, i++;
		clf[rs[nr - 1]]++;
		if (rs[nr - 1] == 16)
			clf[v]++;
	}
	return nr;
}

size_t deflate_bound(const struct deflate_tokens *T)
{
	/* a token takes at most 15 + 5 + 15 + 13 bits; the header under 400 bytes */
	return 6 * (T->n + 1) + 512;
}

/* the block's header: the code lengths of both codes, by a third code */
static void write_header(struct bits *b, const unsigned char *lll, const unsigned char *dl, int hlit, int hdist)
{
	static const int order[NCL] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
	unsigned char all[NLL + ND], rs[NLL + ND], rx[NLL + ND], cll[NCL];
	unsigned clf[NCL] = {0};
	uint32_t clc[NCL];
	memcpy(all, lll, (size_t)hlit), memcpy(all + hlit, dl, (size_t)hdist);
	int nr = length_runs(all, hlit + hdist, rs, rx, clf), hclen = NCL;
	two_used(clf, NCL);
	code_lengths(clf, NCL, 7, cll);
	canonical(cll, NCL, clc);
	while (hclen > 4 && !cll[order[hclen - 1]])
		hclen--;
	put(b, 1, 1), put(b, 2, 2);            /* the last block, dynamic codes */
	put(b, (uint32_t)(hlit - 257), 5), put(b, (uint32_t)(hdist - 1), 5), put(b, (uint32_t)(hclen - 4), 4);
	for (int k = 0; k < hclen; k++)
		put(b, cll[order[k]], 3);
	for (int r = 0; r < nr; r++) {
		put(b, clc[rs[r]], cll[rs[r]]);
		if (rs[r] >= 16)
			put(b, rx[r], rs[r] == 16 ? 2 : rs[r] == 17 ? 3 : 7);
	}
}

size_t deflate_write(const struct deflate_tokens *T, unsigned char *out)
{
	unsigned llf[NLL], df[ND];
	unsigned char lll[NLL], dl[ND];
	uint32_t llc[NLL], dc[ND];
	struct bits b = {out, 0, 0, 0};
	int hlit = NLL, hdist = ND;
	memcpy(llf, T->ll_freq, sizeof llf), memcpy(df, T->d_freq, sizeof df);
	llf[256]++;                             /* the end of block */
	if (!T->n)
		llf[0]++;
	two_used(df, ND);
	code_lengths(llf, NLL, 15, lll), code_lengths(df, ND, 15, dl);
	canonical(lll, NLL, llc), canonical(dl, ND, dc);
	while (hlit > 257 && !lll[hlit - 1])
		hlit--;
	while (hdist > 1 && !dl[hdist - 1])
		hdist--;
	write_header(&b, lll, dl, hlit, hdist);
	for (size_t i = 0; i < T->n; i++) {
		const struct deflate_token *k = &T->t[i];
		put(&b, llc[k->ll], lll[k->ll]);
		if (k->nlx)
			put(&b, k->lx, k->nlx);
		if (k->d != 255) {
			put(&b, dc[k->d], dl[k->d]);
			if (k->ndx)
				put(&b, k->dx, k->ndx);
		}
	}
	put(&b, llc[256], lll[256]);
	put(&b, 0, 7);                          /* to a whole byte */
	return b.n;
}
