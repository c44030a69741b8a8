// image_exr.cc: the OpenEXR C++ API behind lib/common/image_io.h's C functions.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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
