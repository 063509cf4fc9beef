# Convenience targets for machines that already have make; each calls run.sh, which installs
# what is missing (a fresh Debian has no make: use `bash run.sh demo|test` there).
.PHONY: demo test bench build clean
demo:
	bash run.sh demo
test:
	bash run.sh test
bench:
	bash run.sh bench
build:
	bash run.sh build
clean:
	rm -rf build demo-out
