/* vec4.c: the cap on the variants FMA_PICK takes, read once before main. */
#include <stdlib.h>
#include <string.h>

#include "util.h"
#include "vec4.h"

int simd_cap = SIMD_AVX512;

__attribute__((constructor)) static void simd_cap_init(void)
{
	static const char *names[] = {"any", "fma", "avx512"};
	const char *s = getenv("APPFAB_SIMD");
	if (!s || !*s)
		return;
	for (int i = 0; i < 3; i++)
		if (!strcmp(s, names[i])) {
			simd_cap = i;
			return;
		}
	/* a library does not end the program that loads it: the plainest variant runs,
	 * which every machine has, and the figures say so */
	simd_cap = SIMD_ANY;
	warn("APPFAB_SIMD: '%s' is not any, fma or avx512: the plain variant (any) is used", s);
}
