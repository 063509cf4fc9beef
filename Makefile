# Convenience targets for machines that already have make; each calls run.sh, which installs
# what is missing (a fresh Debian has no make: use `bash run.sh demo|test` there).
.PHONY: demo test bench build fuzz sanitize clean
demo:
	bash run.sh demo
test:
	bash run.sh test
bench:
	bash run.sh bench
build:
	bash run.sh build
fuzz:
	bash run.sh fuzz
sanitize:
	bash run.sh sanitize
clean:
	rm -rf build build-analysis build-fuzz build-sanitize demo-out
