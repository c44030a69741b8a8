/* linsolve.h: small dense linear systems (the sizes of ink sets and magnet counts). */
#ifndef APPFAB_LINSOLVE_H
#define APPFAB_LINSOLVE_H

/* Solves A x = b for n x n row-major A (destroyed) by Gaussian elimination with
 * partial pivoting; b becomes x. Returns -1 when a pivot is below rel times the
 * largest entry of A (0 for exact zeros only). */
int linsolve(double *A, double *b, int n, double rel);

#endif
