# reproducible.mk: `make check` for the make-driven example builds: build OUT
# twice from scratch and compare every file. Set BUILD_NAME before including.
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
