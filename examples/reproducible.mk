# reproducible.mk: `make check` for the make-driven example builds: build OUT
# twice from scratch and compare every file. Set BUILD_NAME before including.
# Under make -j the programs run side by side, each with its OpenMP team: idle
# threads sleep rather than spin on the cores the others need (README, Gamut
# mapping, gives tests/bench/tiles.sh's figures for both).
export OMP_WAIT_POLICY ?= passive
check:
	rm -rf $(OUT) $(OUT).first
	$(MAKE) all
	mv $(OUT) $(OUT).first
	$(MAKE) all
	@for f in $$(cd $(OUT) && ls); do cmp $(OUT).first/$$f $(OUT)/$$f || exit 1; done; \
		echo "$(BUILD_NAME) build: reproducible ($$(ls $(OUT) | wc -l) files identical)"

clean:
	rm -rf $(OUT) $(OUT).first

.PHONY: all check clean
