# A make-driven print build: an svBRDF in, its separations out, byte for byte the
# same on every rerun (no time stamps anywhere, fixed seeds). Run from here:
#   make            # builds out/ from the example svBRDF
#   make check      # builds twice from scratch and compares every file
# Inputs: the 12-ink set and an svBRDF made from the Figure 2.9 edge materials.
TOP = ../..
BIN = $(TOP)/bin
INKS = $(TOP)/examples/inks/inks-12.tsv
OUT = out

all: $(OUT)/separations.done

$(OUT)/inks.afs: $(INKS)
	@mkdir -p $(OUT)
	$(BIN)/rho-sample -q --kind inks --table $(INKS) -o $@

$(OUT)/target.afs: $(TOP)/examples/svbrdf/fig29-edge.tsv
	@mkdir -p $(OUT)
	$(BIN)/rho-sample -q --table $< | $(BIN)/svbrdf-gen --case edge --size 64x32 -o $@

$(OUT)/print.afs: $(OUT)/inks.afs $(OUT)/target.afs
	$(BIN)/project -q --inks $(OUT)/inks.afs --method cluster -k 4 --alpha 1000 \
		--exr $(OUT)/print.exr -o $@ $(OUT)/target.afs

$(OUT)/separations.done: $(OUT)/print.afs
	$(BIN)/separate --prefix $(OUT)/sep $(OUT)/print.afs
	$(BIN)/render -q --size 96 -o $(OUT)/side-by-side.png $(OUT)/target.afs $(OUT)/print.afs
	@touch $@

BUILD_NAME = print
include $(TOP)/examples/reproducible.mk
