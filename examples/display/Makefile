# A make-driven build of one fibre display: a hemisphere routed with base layout,
# its fibres, printable bodies (core STL, cladding STL, a 3MF of both) and the
# projector image of a checkerboard, byte for byte the same on every rerun.
#   make            # builds out/
#   make check      # builds twice from scratch and compares every file
TOP = ../..
BIN = $(TOP)/bin
OUT = out
PY = python3

all: $(OUT)/projector.png

$(OUT)/dome.obj: $(TOP)/examples/fibres/shapes.py
	@mkdir -p $(OUT)
	$(PY) $(TOP)/examples/fibres/shapes.py dome 20 10 > $@

$(OUT)/route.afs: $(OUT)/dome.obj
	$(BIN)/route -q --voxels 12000 --base-layout -o $@ $(OUT)/dome.obj

$(OUT)/fibres.afs: $(OUT)/route.afs
	$(BIN)/mesh-fibers -q --fibres 1000 --gap 0.15 --cores-stl $(OUT)/cores.stl --cladding-stl $(OUT)/cladding.stl \
		--3mf $(OUT)/display.3mf --stats $(OUT)/stats.tsv --picture $(OUT)/fibres.png -o $@ $(OUT)/route.afs

$(OUT)/checker.ppm:
	@mkdir -p $(OUT)
	$(PY) -c "import sys; w = 256; sys.stdout.buffer.write(b'P6 %d %d 255\n' % (w, w) + bytes(v for y in range(w) for x in range(w) for v in ((255, 255, 255) if (x // 32 + y // 32) % 2 == 0 else (30, 30, 200))))" > $@

$(OUT)/projector.png: $(OUT)/fibres.afs $(OUT)/checker.ppm
	$(BIN)/fibre-warp --texture $(OUT)/checker.ppm --compensate -o $@ $(OUT)/fibres.afs

BUILD_NAME = display
include $(TOP)/examples/reproducible.mk
