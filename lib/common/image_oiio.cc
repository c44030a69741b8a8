// image_oiio.cc: OpenImageIO behind lib/common/image_io.h's C functions, built as
// its own shared object (appfab-oiio.so) that lib/common/image_oiio_load.c opens on
// the first image a program reads or writes: Debian's OpenImageIO brings some 260
// libraries, whose loading cost every start of a program that links it 0.32 s.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "image_io.h"
#include "image_oiio.h"

using namespace OIIO;

int oiio_image_write(const char *path, int w, int h, int nch, const float *px, int bits,
                     char *err, size_t errlen)
{
	auto out = ImageOutput::create(path);
	if (!out) {
		snprintf(err, errlen, "no image format for this file name: %s", geterror().c_str());
		return -1;
	}
	TypeDesc t = bits == 8 ? TypeDesc::UINT8 : bits == 16 ? TypeDesc::UINT16 : TypeDesc::FLOAT;
	ImageSpec spec(w, h, nch, t);
	// a fixed time stamp (TIFF writes the current time otherwise): the same pixels
	// must give the same bytes for make-driven print builds
	spec.attribute("DateTime", "1970:01:01 00:00:00");
	if (!out->open(path, spec)) {
		snprintf(err, errlen, "cannot create: %s", out->geterror().c_str());
		return -1;
	}
	if (!out->write_image(TypeDesc::FLOAT, px) || !out->close()) {
		snprintf(err, errlen, "%s", out->geterror().c_str());
		return -1;
	}
	return 0;
}

struct oiio_in {
	// an image in memory (embedded in a glTF file) is read through this proxy,
	// which must outlive the reader: members are destroyed in reverse order
	std::unique_ptr<Filesystem::IOMemReader> mem;
	std::unique_ptr<ImageInput> in;
	int nch;
};

/* A copy of the ICC profile the file embeds, or NULL */
static unsigned char *spec_icc(const ImageSpec &spec, size_t *len)
{
	const ParamValue *p = spec.find_attribute("ICCProfile");
	*len = 0;
	if (!p || p->type().basetype != TypeDesc::UINT8 || p->type().size() == 0)
		return NULL;
	*len = p->type().size();
	unsigned char *icc = (unsigned char *)malloc(*len);
	if (icc)
		memcpy(icc, p->data(), *len);
	else
		*len = 0;
	return icc;
}

/* Colour as the file stores it: OpenImageIO premultiplies colour by an
 * unassociated alpha (PNG's) by default, which halved a PBR base colour whose alpha
 * (opacity) was 0.5. The maps read here are data, not layers to composite. */
static std::unique_ptr<ImageInput> open_straight(const char *path, Filesystem::IOProxy *proxy = nullptr)
{
	ImageSpec config;
	config.attribute("oiio:UnassociatedAlpha", 1);
	// OpenImageIO 2.4 takes the proxy from the configuration; the argument alone
	// still looks for the file
	if (proxy)
		config.attribute("oiio:ioproxy", TypeDesc::PTR, &proxy);
	return ImageInput::open(path, &config, proxy);
}

int oiio_image_read_icc(const char *path, int *w, int *h, int *nch, float **px, int *floating,
                        unsigned char **icc, size_t *icclen, char *err, size_t errlen)
{
	auto in = open_straight(path);
	if (!in) {
		snprintf(err, errlen, "cannot read image: %s", geterror().c_str());
		return -1;
	}
	const ImageSpec &spec = in->spec();
	size_t n = (size_t)spec.width * spec.height * spec.nchannels;
	float *p = (float *)malloc(n * sizeof(float));
	if (!p) {
		snprintf(err, errlen, "out of memory");
		return -1;
	}
	if (!in->read_image(0, 0, 0, spec.nchannels, TypeDesc::FLOAT, p)) {
		/* some readers (PNM) fail on truncated pixels without saying so */
		std::string why = in->geterror();
		snprintf(err, errlen, "cannot read image: %s", why.empty() ? "its pixels are truncated or corrupt" : why.c_str());
		free(p);
		return -1;
	}
	*w = spec.width;
	*h = spec.height;
	*nch = spec.nchannels;
	if (floating)
		*floating = spec.format.is_floating_point();
	if (icc)
		*icc = spec_icc(spec, icclen);
	*px = p;
	in->close();
	return 0;
}


static struct oiio_in *in_open(const char *path, std::unique_ptr<Filesystem::IOMemReader> mem, int *w, int *h,
                                 int *nch, int *floating, char *err, size_t errlen)
{
	auto in = open_straight(path, mem.get());
	if (!in) {
		snprintf(err, errlen, "cannot read image: %s", geterror().c_str());
		return NULL;
	}
	const ImageSpec &spec = in->spec();
	*w = spec.width, *h = spec.height, *nch = spec.nchannels;
	if (floating)
		*floating = spec.format.is_floating_point();
	oiio_in *im = new oiio_in;
	im->nch = spec.nchannels;
	im->mem = std::move(mem);
	im->in = std::move(in);
	return im;
}

struct oiio_in *oiio_image_in_open(const char *path, int *w, int *h, int *nch, int *floating, char *err,
                                    size_t errlen)
{
	return in_open(path, nullptr, w, h, nch, floating, err, errlen);
}

struct oiio_in *oiio_image_in_open_mem(const unsigned char *bytes, size_t len, const char *ext, int *w, int *h,
                                        int *nch, int *floating, char *err, size_t errlen)
{
	std::string name = std::string("embedded.") + ext;
	auto mem = std::unique_ptr<Filesystem::IOMemReader>(new Filesystem::IOMemReader(bytes, len));
	return in_open(name.c_str(), std::move(mem), w, h, nch, floating, err, errlen);
}

int oiio_image_reads_extension(const char *ext)
{
	// "tiff:tif,tiff;jpeg:jpg,jpe,jpeg;...": every format's extensions; a format
	// counts only when input_format_list has a reader for it
	static const std::string list = std::string(OIIO::get_string_attribute("extension_list"));
	static const std::string readers = "," + std::string(OIIO::get_string_attribute("input_format_list")) + ",";
	std::string e(ext);
	for (auto &c : e)
		c = (char)tolower((unsigned char)c);
	for (size_t i = 0; !e.empty() && i < list.size();) {
		size_t semi = list.find(';', i), colon;
		if (semi == std::string::npos)
			semi = list.size();
		colon = list.find(':', i);
		if (colon != std::string::npos && colon < semi) {
			std::string fmt = list.substr(i, colon - i), exts = "," + list.substr(colon + 1, semi - colon - 1) + ",";
			if (exts.find("," + e + ",") != std::string::npos && readers.find("," + fmt + ",") != std::string::npos)
				return 1;
		}
		i = semi + 1;
	}
	return 0;
}

int oiio_image_in_rows(struct oiio_in *im, int y0, int y1, float *px, char *err, size_t errlen)
{
	if (!im->in->read_scanlines(0, 0, y0, y1, 0, 0, im->nch, TypeDesc::FLOAT, px)) {
		std::string why = im->in->geterror();
		snprintf(err, errlen, "cannot read image: %s (rows %d to %d)",
		         why.empty() ? "its pixels are truncated or corrupt" : why.c_str(), y0, y1 - 1);
		return -1;
	}
	return 0;
}

unsigned char *oiio_image_in_icc(const struct oiio_in *im, size_t *len)
{
	return spec_icc(im->in->spec(), len);
}

int oiio_image_in_chromaticities(const struct oiio_in *im, float c[8])
{
	const ParamValue *p = im->in->spec().find_attribute("chromaticities");
	if (!p || p->type() != TypeDesc(TypeDesc::FLOAT, 8))
		return 0;
	memcpy(c, p->data(), 8 * sizeof *c);
	return 1;
}

void oiio_image_in_close(struct oiio_in *im)
{
	if (im)
		im->in->close();
	delete im;
}

struct image_out {
	std::unique_ptr<ImageOutput> out;
	int y;
};

struct image_out *oiio_image_out_open(const char *path, int w, int h, int nch, int bits, double dpi, char *err,
                                      size_t errlen)
{
	auto out = ImageOutput::create(path);
	if (!out) {
		snprintf(err, errlen, "no image format for this file name: %s", geterror().c_str());
		return NULL;
	}
	TypeDesc t = bits == 8 ? TypeDesc::UINT8 : bits == 16 ? TypeDesc::UINT16 : TypeDesc::FLOAT;
	ImageSpec spec(w, h, nch, t);
	spec.attribute("DateTime", "1970:01:01 00:00:00");
	// strips of a few rows, so a reader never needs the whole image either
	spec.attribute("tiff:RowsPerStrip", 16);
	if (dpi > 0) {
		spec.attribute("XResolution", (float)dpi);
		spec.attribute("YResolution", (float)dpi);
		spec.attribute("ResolutionUnit", "inch");
	}
	if (!out->open(path, spec)) {
		snprintf(err, errlen, "cannot create: %s", out->geterror().c_str());
		return NULL;
	}
	image_out *o = new image_out;
	o->out = std::move(out);
	o->y = 0;
	return o;
}

int oiio_image_out_row(struct image_out *o, const float *row, char *err, size_t errlen)
{
	if (!o->out->write_scanline(o->y++, 0, TypeDesc::FLOAT, row)) {
		snprintf(err, errlen, "%s", o->out->geterror().c_str());
		return -1;
	}
	return 0;
}

int oiio_image_out_close(struct image_out *o, char *err, size_t errlen)
{
	int rc = 0;
	if (!o->out->close()) {
		snprintf(err, errlen, "%s", o->out->geterror().c_str());
		rc = -1;
	}
	delete o;
	return rc;
}
