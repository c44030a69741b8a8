// threemf.cc: 3MF through lib3mf (its C-style interface, in namespace NMR):
// one mesh object per body with an object-level base material, since slicers
// honour those more reliably than per-triangle properties.
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

#define TRY(call, what) do { if ((call) != 0) { snprintf(err, errlen, "lib3mf: %s failed", what); goto out; } } while (0)

extern "C" int threemf_write(const char *path, const struct threemf_object *obj, int n, char *err, size_t errlen)
{
	PLib3MFModel *model = nullptr;
	PLib3MFModelBaseMaterial *mat = nullptr;
	PLib3MFModelWriter *writer = nullptr;
	DWORD matid = 0;
	int rc = -1;
	const char *tmp = ofile_path(path);     /* staged with the program's other outputs */
	std::vector<PLib3MFModelMeshObject *> meshes;
	TRY(lib3mf_createmodel(&model), "creating a model");
	TRY(lib3mf_model_addbasematerialgroup(model, &mat), "adding materials");
	TRY(lib3mf_resource_getresourceid(mat, &matid), "reading the material group's id");
	for (int i = 0; i < n; i++) {
		DWORD mi = 0;
		PLib3MFModelMeshObject *mesh = nullptr;
		PLib3MFDefaultPropertyHandler *ph = nullptr;
		PLib3MFModelBuildItem *item = nullptr;
		TRY(lib3mf_basematerial_addmaterialutf8(mat, obj[i].material, obj[i].rgb[0], obj[i].rgb[1], obj[i].rgb[2], &mi),
		    "adding a material");
		TRY(lib3mf_model_addmeshobject(model, &mesh), "adding a mesh");
		meshes.push_back(mesh);
		TRY(lib3mf_object_setnameutf8(mesh, obj[i].name), "naming a mesh");
		TRY(lib3mf_object_setuuidutf8(mesh, content_uuid(obj[i].mesh, 2 * i).c_str()), "setting an object's UUID");
		std::vector<MODELMESHVERTEX> v(obj[i].mesh->nv);
		std::vector<MODELMESHTRIANGLE> t(obj[i].mesh->nf);
		for (int k = 0; k < obj[i].mesh->nv; k++)
			for (int d = 0; d < 3; d++)
				v[k].m_fPosition[d] = (float)obj[i].mesh->v[3 * k + d];
		for (int k = 0; k < obj[i].mesh->nf; k++)
			for (int d = 0; d < 3; d++)
				t[k].m_nIndices[d] = (DWORD)obj[i].mesh->f[3 * k + d];
		TRY(lib3mf_meshobject_setgeometry(mesh, v.data(), (DWORD)v.size(), t.data(), (DWORD)t.size()), "setting geometry");
		TRY(lib3mf_object_createdefaultpropertyhandler(mesh, &ph), "creating a property handler");
		TRY(lib3mf_defaultpropertyhandler_setbasematerial(ph, matid, mi), "setting the object's material");
		lib3mf_release(ph);
		TRY(lib3mf_model_addbuilditem(model, mesh, nullptr, &item), "adding a build item");
		TRY(lib3mf_builditem_setuuidutf8(item, content_uuid(obj[i].mesh, 2 * i + 1).c_str()), "setting a build item's UUID");
		lib3mf_release(item);
	}
	if (n > 0)
		TRY(lib3mf_model_setbuilduuidutf8(model, content_uuid(obj[0].mesh, 1000).c_str()), "setting the build's UUID");
	TRY(lib3mf_model_querywriter(model, "3mf", &writer), "creating the writer");
	if (lib3mf_writer_writetofileutf8(writer, tmp) != 0) {
		snprintf(err, errlen, "cannot write (lib3mf)");
		goto out;
	}
	rc = 0;
out:
	if (rc)
		ofile_drop(tmp);
	if (writer)
		lib3mf_release(writer);
	for (auto m : meshes)
		lib3mf_release(m);
	if (mat)
		lib3mf_release(mat);
	if (model)
		lib3mf_release(model);
	return rc;
}
