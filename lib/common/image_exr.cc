// image_exr.cc: the OpenEXR C++ API behind lib/common/image_io.h's C functions.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "image_io.h"

extern "C" int exr_read_rgb(const char *path, int *w, int *h, float **rgb, char *err, size_t errlen)
{
	try {
		Imf::InputFile file(path);
		Imath::Box2i dw = file.header().dataWindow();
		int W = dw.max.x - dw.min.x + 1, H = dw.max.y - dw.min.y + 1;
		const Imf::ChannelList &ch = file.header().channels();
		if (!ch.findChannel("R") || !ch.findChannel("G") || !ch.findChannel("B")) {
			snprintf(err, errlen, "EXR has no R, G, B channels");
			return -1;
		}
		float *px = (float *)malloc(sizeof(float) * 3 * (size_t)W * (size_t)H);
		if (!px) {
			snprintf(err, errlen, "out of memory");
			return -1;
		}
		Imf::FrameBuffer fb;
		char *base = (char *)(px - 3 * ((size_t)dw.min.x + (size_t)dw.min.y * W));
		const char *names[3] = {"R", "G", "B"};
		for (int c = 0; c < 3; c++)
			fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float),
			                               3 * sizeof(float), 3 * sizeof(float) * (size_t)W));
		file.setFrameBuffer(fb);
		file.readPixels(dw.min.y, dw.max.y);
		*w = W;
		*h = H;
		*rgb = px;
		return 0;
	} catch (const std::exception &e) {
		snprintf(err, errlen, "cannot read EXR: %s", e.what());
		return -1;
	}
}

extern "C" int exr_write_channels(const char *path, int w, int h, int nch, const char *const *names,
                                  const float *px, char *err, size_t errlen)
{
	try {
		Imf::Header hdr(w, h);
		for (int c = 0; c < nch; c++)
			hdr.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
		Imf::OutputFile file(path, hdr);
		Imf::FrameBuffer fb;
		for (int c = 0; c < nch; c++)
			fb.insert(names[c], Imf::Slice(Imf::FLOAT, (char *)(px + c), nch * sizeof(float),
			                               nch * sizeof(float) * (size_t)w));
		file.setFrameBuffer(fb);
		file.writePixels(h);
		return 0;
	} catch (const std::exception &e) {
		snprintf(err, errlen, "cannot write EXR: %s", e.what());
		return -1;
	}
}

struct exr_out {
	Imf::OutputFile *file;
	int w, nch;
	std::vector<std::string> names;
};

extern "C" struct exr_out *exr_out_open(const char *path, int w, int h, int nch, const char *const *names,
                                        char *err, size_t errlen)
{
	try {
		Imf::Header hdr(w, h);
		for (int c = 0; c < nch; c++)
			hdr.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
		exr_out *o = new exr_out;
		o->file = new Imf::OutputFile(path, hdr);
		o->w = w, o->nch = nch;
		for (int c = 0; c < nch; c++)
			o->names.push_back(names[c]);
		return o;
	} catch (const std::exception &e) {
		snprintf(err, errlen, "cannot write EXR: %s", e.what());
		return NULL;
	}
}

extern "C" int exr_out_row(struct exr_out *o, const float *row, char *err, size_t errlen)
{
	try {
		// the slice's base is placed so that the current scanline's pixels land on row
		int y = o->file->currentScanLine();
		char *base = (char *)row - (size_t)y * o->nch * sizeof(float) * (size_t)o->w;
		Imf::FrameBuffer fb;
		for (int c = 0; c < o->nch; c++)
			fb.insert(o->names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), o->nch * sizeof(float),
			                                  o->nch * sizeof(float) * (size_t)o->w));
		o->file->setFrameBuffer(fb);
		o->file->writePixels(1);
		return 0;
	} catch (const std::exception &e) {
		snprintf(err, errlen, "cannot write EXR: %s", e.what());
		return -1;
	}
}

extern "C" int exr_out_close(struct exr_out *o, char *err, size_t errlen)
{
	int rc = 0;
	try {
		delete o->file;
	} catch (const std::exception &e) {
		snprintf(err, errlen, "cannot write EXR: %s", e.what());
		rc = -1;
	}
	delete o;
	return rc;
}
