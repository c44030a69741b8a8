// threemf.cc: 3MF through lib3mf (its C-style interface, in namespace NMR): one
// mesh object holding every body, a base material per triangle (the first body's
// also the object's), and PrusaSlicer's model config naming each body's extruder.
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <string>
#include <vector>
#include <unistd.h>
#include <lib3mf/Model/COM/NMR_DLLInterfaces.h>
#include <zlib.h>

extern "C" {
#include "ofile.h"
#include "fibre.h"
}

using namespace NMR;

/* lib3mf draws random UUIDs; ours come from the content, so a rebuild gives the
 * same bytes (a version-4-shaped UUID from two CRCs) */
static std::string content_uuid(const struct trimesh *m, int salt)
{
	uLong a = crc32(0L, (const Bytef *)m->v, (uInt)(sizeof(double) * 3 * m->nv));
	uLong b = crc32((uLong)salt, (const Bytef *)m->f, (uInt)(sizeof(int) * 3 * m->nf));
	char s[64];
	snprintf(s, sizeof s, "%08lx-%04lx-4%03lx-8%03lx-%08lx%04x", a & 0xffffffffUL, (b >> 16) & 0xffff, b & 0xfff,
	         (a >> 20) & 0xfff, b & 0xffffffffUL, salt & 0xffff);
	return s;
}

/* PrusaSlicer ignores 3MF base materials (its issue 4503) and takes extruders from
 * its own Metadata/Slic3r_PE_model.config: one volume per body, a range of the
 * object's triangles, each with its extruder. */
static std::string prusa_config(DWORD objid, const struct threemf_object *obj, int n)
{
	std::string c = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<config>\n";
	char line[512];
	long first = 0;
	snprintf(line, sizeof line, " <object id=\"%lu\" instances_count=\"1\">\n  <metadata type=\"object\" key=\"name\" "
	         "value=\"fibre display\"/>\n  <metadata type=\"object\" key=\"extruder\" value=\"%d\"/>\n",
	         (unsigned long)objid, obj[0].extruder);
	c += line;
	for (int i = 0; i < n; i++) {
		long last = first + obj[i].mesh->nf - 1;
		snprintf(line, sizeof line, "  <volume firstid=\"%ld\" lastid=\"%ld\">\n   <metadata type=\"volume\" key=\"name\" "
		         "value=\"%s\"/>\n   <metadata type=\"volume\" key=\"volume_type\" value=\"ModelPart\"/>\n   <metadata "
		         "type=\"volume\" key=\"extruder\" value=\"%d\"/>\n  </volume>\n", first, last, obj[i].name, obj[i].extruder);
		c += line;
		first = last + 1;
	}
	return c + " </object>\n</config>\n";
}

/* lib3mf's handles, released in the order given (NULL ones skipped) */
static void release(std::initializer_list<PLib3MFBase *> handles)
{
	for (PLib3MFBase *h : handles)
		if (h)
			lib3mf_release(h);
}

#define TRY(call, what) do { if ((call) != 0) { snprintf(err, errlen, "lib3mf: %s failed", what); goto out; } } while (0)
#define TRY_RET(call, what) do { if ((call) != 0) { snprintf(err, errlen, "lib3mf: %s failed", what); return -1; } } while (0)

/* the bodies' triangles one after the other in one mesh, each with its body's
 * material (added to mat, resource matid) */
struct bodies {
	std::vector<MODELMESHVERTEX> v;
	std::vector<MODELMESHTRIANGLE> t;
	std::vector<DWORD> tmat, tgrp;
};

static int gather(PLib3MFModelBaseMaterial *mat, DWORD matid, const struct threemf_object *obj, int n, bodies &b,
                  char *err, size_t errlen)
{
	for (int i = 0; i < n; i++) {
		DWORD mi = 0, base = (DWORD)b.v.size();
		TRY_RET(lib3mf_basematerial_addmaterialutf8(mat, obj[i].material, obj[i].rgb[0], obj[i].rgb[1], obj[i].rgb[2],
		                                            &mi),
		        "adding a material");
		for (int k = 0; k < obj[i].mesh->nv; k++) {
			MODELMESHVERTEX q;
			for (int d = 0; d < 3; d++)
				q.m_fPosition[d] = (float)obj[i].mesh->v[3 * k + d];
			b.v.push_back(q);
		}
		for (int k = 0; k < obj[i].mesh->nf; k++) {
			MODELMESHTRIANGLE q;
			for (int d = 0; d < 3; d++)
				q.m_nIndices[d] = base + (DWORD)obj[i].mesh->f[3 * k + d];
			b.t.push_back(q);
			b.tmat.push_back(mi);
			b.tgrp.push_back(matid);
		}
	}
	return 0;
}

/* the object's material, and each triangle's */
static int materials(PLib3MFModelMeshObject *mesh, DWORD matid, const bodies &b, char *err, size_t errlen)
{
	PLib3MFDefaultPropertyHandler *dph = nullptr;
	PLib3MFPropertyHandler *ph = nullptr;
	TRY_RET(lib3mf_object_createdefaultpropertyhandler(mesh, &dph), "creating a property handler");
	int rc = lib3mf_defaultpropertyhandler_setbasematerial(dph, matid, b.tmat.empty() ? 0 : b.tmat[0]);
	lib3mf_release(dph);
	TRY_RET(rc, "setting the object's material");
	TRY_RET(lib3mf_meshobject_createpropertyhandler(mesh, &ph), "creating a triangle property handler");
	rc = lib3mf_propertyhandler_setbasematerialarray(ph, (DWORD *)b.tgrp.data(), (DWORD *)b.tmat.data());
	lib3mf_release(ph);
	TRY_RET(rc, "setting the triangles' materials");
	return 0;
}

extern "C" int threemf_write(const char *path, const struct threemf_object *obj, int n, char *err, size_t errlen)
{
	PLib3MFModel *model = nullptr;
	PLib3MFModelBaseMaterial *mat = nullptr;
	PLib3MFModelWriter *writer = nullptr;
	PLib3MFModelMeshObject *mesh = nullptr;
	PLib3MFModelAttachment *att = nullptr;
	PLib3MFModelBuildItem *item = nullptr;
	DWORD matid = 0, objid = 0;
	int rc = -1;
	const char *tmp = ofile_path_try(path, err, errlen);     /* staged with the program's other outputs */
	bodies b;
	std::string config;
	if (!tmp)
		return -1;
	/* one object, the bodies' triangles one after the other, each triangle with its
	 * body's material: a slicer keeps the bodies together and in register */
	TRY(lib3mf_createmodel(&model), "creating a model");
	TRY(lib3mf_model_addbasematerialgroup(model, &mat), "adding materials");
	TRY(lib3mf_resource_getresourceid(mat, &matid), "reading the material group's id");
	if (gather(mat, matid, obj, n, b, err, errlen) < 0)
		goto out;
	TRY(lib3mf_model_addmeshobject(model, &mesh), "adding a mesh");
	TRY(lib3mf_object_setnameutf8(mesh, "fibre display"), "naming the mesh");
	if (n > 0)
		TRY(lib3mf_object_setuuidutf8(mesh, content_uuid(obj[0].mesh, 0).c_str()), "setting the object's UUID");
	TRY(lib3mf_meshobject_setgeometry(mesh, b.v.data(), (DWORD)b.v.size(), b.t.data(), (DWORD)b.t.size()),
	    "setting geometry");
	if (materials(mesh, matid, b, err, errlen) < 0)
		goto out;
	TRY(lib3mf_model_addbuilditem(model, mesh, nullptr, &item), "adding a build item");
	if (n > 0)
		TRY(lib3mf_builditem_setuuidutf8(item, content_uuid(obj[0].mesh, 1).c_str()), "setting a build item's UUID");
	if (n > 0)
		TRY(lib3mf_model_setbuilduuidutf8(model, content_uuid(obj[0].mesh, 1000).c_str()), "setting the build's UUID");
	TRY(lib3mf_resource_getresourceid(mesh, &objid), "reading the object's id");
	config = prusa_config(objid, obj, n);
	TRY(lib3mf_model_addattachmentutf8(model, (LPSTR) "/Metadata/Slic3r_PE_model.config",
	                                   (LPSTR) "http://schemas.slic3r.org/3mf/2017/06/model-config", &att),
	    "adding PrusaSlicer's model config");
	TRY(lib3mf_attachment_readfrombuffer(att, (BYTE *)config.data(), config.size()), "filling PrusaSlicer's model config");
	TRY(lib3mf_model_querywriter(model, "3mf", &writer), "creating the writer");
	if (lib3mf_writer_writetofileutf8(writer, tmp) != 0) {
		snprintf(err, errlen, "cannot write (lib3mf)");
		goto out;
	}
	rc = 0;
out:
	if (rc)
		ofile_drop(tmp);
	release({writer, att, item, mesh, mat, model});
	return rc;
}

/* A 3MF file's build: every build item's mesh object, placed by the item's
 * transform, as one mesh, and the unit the file is drawn in (a 3MF says so; OBJ,
 * STL, OFF and PLY do not) in *unit_mm. */
extern "C" int mesh_read_3mf(const char *path, struct mesh *m, double *unit_mm, char *err, size_t errlen)
{
	static const double mm_of[6] = {1e-3, 1, 10, 25.4, 304.8, 1000};
	PLib3MFModel *model = nullptr;
	PLib3MFModelReader *reader = nullptr;
	PLib3MFModelBuildItemIterator *items = nullptr;
	std::vector<double> xyz;
	std::vector<int> tri;
	DWORD unit = 1;
	BOOL more = 0;
	int rc = -1;
	memset(m, 0, sizeof *m);
	FILE *probe = fopen(path, "rb");
	if (!probe) {
		snprintf(err, errlen, "cannot open: %s", strerror(errno));
		return -1;
	}
	fclose(probe);
	TRY(lib3mf_createmodel(&model), "creating a model");
	TRY(lib3mf_model_queryreader(model, "3mf", &reader), "making a reader");
	if (lib3mf_reader_readfromfileutf8(reader, path) != 0) {
		snprintf(err, errlen, "not a readable 3MF file (lib3mf could not read it)");
		goto out;
	}
	TRY(lib3mf_model_getunit(model, &unit), "reading the unit");
	*unit_mm = unit < 6 ? mm_of[unit] : 1;
	TRY(lib3mf_model_getbuilditems(model, &items), "listing the build");
	while (lib3mf_builditemiterator_movenext(items, &more) == 0 && more) {
		PLib3MFModelBuildItem *item = nullptr;
		PLib3MFModelObjectResource *obj = nullptr;
		MODELTRANSFORM tr;
		BOOL mesh = 0, has = 0;
		DWORD nv = 0, nt = 0;
		TRY(lib3mf_builditemiterator_getcurrent(items, &item), "reading a build item");
		TRY(lib3mf_builditem_getobjectresource(item, &obj), "reading a build item's object");
		TRY(lib3mf_object_ismeshobject(obj, &mesh), "reading an object's kind");
		if (!mesh) {
			snprintf(err, errlen, "a build item is made of components, which are not read: flatten it to a mesh");
			release({obj, item});
			goto out;
		}
		TRY(lib3mf_builditem_hasobjecttransform(item, &has), "reading a transform");
		if (has)
			TRY(lib3mf_builditem_getobjecttransform(item, &tr), "reading a transform");
		TRY(lib3mf_meshobject_getvertexcount(obj, &nv), "counting vertices");
		TRY(lib3mf_meshobject_gettrianglecount(obj, &nt), "counting triangles");
		std::vector<MODELMESHVERTEX> v(nv ? nv : 1);
		std::vector<MODELMESHTRIANGLE> t(nt ? nt : 1);
		TRY(lib3mf_meshobject_getvertices(obj, v.data(), nv, nullptr), "reading vertices");
		TRY(lib3mf_meshobject_gettriangleindices(obj, t.data(), nt, nullptr), "reading triangles");
		int base = (int)(xyz.size() / 3);
		for (DWORD i = 0; i < nv; i++) {
			const float *p = v[i].m_fPosition;
			for (int k = 0; k < 3; k++)
				xyz.push_back(has ? (double)tr.m_fFields[k][0] * p[0] + (double)tr.m_fFields[k][1] * p[1] +
				                        (double)tr.m_fFields[k][2] * p[2] + tr.m_fFields[k][3]
				                  : p[k]);
		}
		for (DWORD i = 0; i < nt; i++)
			for (int k = 0; k < 3; k++)
				tri.push_back(base + (int)t[i].m_nIndices[k]);
		release({obj, item});
	}
	if (tri.empty()) {
		snprintf(err, errlen, "the 3MF file builds no triangle");
		goto out;
	}
	m->nv = (int)(xyz.size() / 3), m->nf = (int)(tri.size() / 3);
	m->xyz = (double *)malloc(xyz.size() * sizeof *m->xyz);
	m->tri = (int *)malloc(tri.size() * sizeof *m->tri);
	if (!m->xyz || !m->tri) {
		snprintf(err, errlen, "out of memory");
		goto out;
	}
	memcpy(m->xyz, xyz.data(), xyz.size() * sizeof *m->xyz);
	memcpy(m->tri, tri.data(), tri.size() * sizeof *m->tri);
	rc = 0;
out:
	release({items, reader, model});
	return rc;
}
