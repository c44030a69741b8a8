/* brdf.h: analytic isotropic BRDF models, evaluated per RGB channel. */
#ifndef APPFAB_BRDF_H
#define APPFAB_BRDF_H

enum brdf_model { BRDF_LAMBERT, BRDF_WARD, BRDF_PHONG, BRDF_GGX, BRDF_ABC };
enum fresnel_kind { FRESNEL_NONE, FRESNEL_SCHLICK, FRESNEL_EXACT };

struct brdf {
	int model;
	double kd[3];   /* diffuse albedo: f_d = kd / pi */
	double ks[3];   /* specular scale (Ward, Phong, GGX with exact Fresnel) */
	double f0[3];   /* Schlick reflectance at normal incidence (GGX) */
	double alpha;   /* Ward and GGX roughness */
	double n;       /* Blinn-Phong exponent */
	double A[3], B, C; /* ABC NDF */
	double ior;     /* index of refraction (ABC; GGX with exact Fresnel) */
	int fresnel;    /* GGX: FRESNEL_SCHLICK (f0) or FRESNEL_EXACT (ior, ks) */
};

int brdf_model_parse(const char *s);   /* -1 if unknown */
const char *brdf_model_name(int model);
/* Checks parameters (finite, in range); 0 or -1 with a reason in err. */
int brdf_check(const struct brdf *b, char *err, unsigned long errlen);
/* f(i, o) for unit directions in the local frame (z the normal), both above. */
void brdf_eval(const struct brdf *b, const double i[3], const double o[3], double f[3]);
/* Unpolarised Fresnel reflectance of a dielectric at incidence cosine c. */
double fresnel_dielectric(double c, double ior);

#endif
