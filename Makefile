# lifelong_nav — one entry point for users and CI.
#   make demo   install, build, train, drive, transfer, report
#   make test   install, build, run every test (gtest, pytest, rostest); last line "N passed, N failed"
#   make build  install, build; leaves build/devel/setup.bash
#   make bench / make reproduce   long runs (benchmarks, paper reproduction)
SHELL := /bin/bash
# Debian's /usr/bin/python3 is the one that has rospy; a pyenv python3 earlier on PATH must not win.
export PATH := /usr/bin:/bin:/usr/sbin:/sbin:$(PATH)

BUILD_DIR ?= $(CURDIR)/build
JOBS ?= 2
PY := /usr/bin/python3

APT_PACKAGES := build-essential cmake catkin ros-base-dev libroscpp-dev python3-rospy libactionlib-dev \
  libactionlib-msgs-dev libtf2-ros-dev libtf2-dev libroslib-dev libdiagnostic-updater-dev python3-diagnostic-msgs ros-robot-state-publisher python3-rostest rosbash python3-catkin-pkg \
  libnav-msgs-dev libgeometry-msgs-dev libsensor-msgs-dev libstd-msgs-dev libstd-srvs-dev \
  libvisualization-msgs-dev libros-rosgraph-msgs-dev python3-actionlib python3-tf2-ros \
  python3-nav-msgs python3-geometry-msgs python3-sensor-msgs python3-std-msgs python3-std-srvs \
  python3-visualization-msgs python3-rosgraph-msgs \
  libeigen3-dev libbullet-dev libyaml-cpp-dev libgtest-dev \
  python3-yaml python3-numpy python3-matplotlib python3-pytest pybind11-dev python3-pybind11 \
  clang-14 libclang-rt-14-dev libfuzzer-14-dev python3-distributed \
  python3-scipy python3-skimage python3-networkx python3-pil

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all deps build test demo bench reproduce clean format screenshot

all: build

# Installs only what is missing, so a second run is a no-op and needs no network.
deps:
	@missing=""; for p in $(APT_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "[deps] installing:$$missing"; \
	  $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
	  $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $$missing >/dev/null; \
	else echo "[deps] all apt packages present"; fi

# catkin sees the package through $(BUILD_DIR)/src/lifelong_nav, a folder of symlinks to every top-level
# entry of the repository except the build trees. rosrun ignores executables under <package>/build/, so
# with the repository itself as the package it could not run the tools in build/devel; through the
# link folder the package has no build/ and `rosrun lifelong_nav train` finds build/devel/lib/lifelong_nav.
PKG_LINK := $(BUILD_DIR)/src/lifelong_nav

.PHONY: link-package
link-package:
	@mkdir -p $(PKG_LINK)
	@find $(PKG_LINK) -maxdepth 1 -type l ! -exec test -e {} \; -delete
	@for entry in $(CURDIR)/* $(CURDIR)/.clang-format; do \
	  name=$$(basename $$entry); \
	  case "$$name" in build|build_*) continue;; esac; \
	  [ "$$entry" -ef "$(BUILD_DIR)" ] && continue; \
	  ln -sfn $$entry $(PKG_LINK)/$$name; \
	done

# The DQN trainer's flags (cmake/dqn_build.cmake): a plain catkin/CMake build gets the portable x86-64 baseline;
# this local build opts in to -march=native (AVX-512 kernels here), the build docs/results and `make reproduce`
# were measured with. DQN_MARCH= (empty) gives the portable build, DQN_MARCH=x86-64-v3 the AVX2 one.
DQN_MARCH ?= native

$(BUILD_DIR)/Makefile: CMakeLists.txt package.xml $(wildcard cmake/*.cmake) | link-package
	@mkdir -p $(BUILD_DIR)
	cmake -S $(PKG_LINK) -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=$(PY) \
	  -DCATKIN_DEVEL_PREFIX=$(BUILD_DIR)/devel -DLN_AREAS="core;dqn;transfer;sim;apps;python;fuzz" \
	  -DLN_DQN_NATIVE=OFF -DLN_DQN_MARCH=$(DQN_MARCH) > $(BUILD_DIR)/cmake.log \
	  || { cat $(BUILD_DIR)/cmake.log; exit 1; }

build: deps link-package $(BUILD_DIR)/Makefile
	cmake --build $(BUILD_DIR) -j$(JOBS) --target all tests
	@test -f $(BUILD_DIR)/devel/setup.bash && echo "[build] source $(BUILD_DIR)/devel/setup.bash"

test: build
	$(PY) tools/run_tests.py --build-dir $(BUILD_DIR)

demo: build
	BUILD_DIR=$(BUILD_DIR) bash tools/demo.sh

bench: build
	BUILD_DIR=$(BUILD_DIR) bash bench/run_bench.sh

# make reproduce: the sweeps tools/reproduce/*.yaml on the local default (one single-threaded Dask worker per core;
# docs/sweeps.md), then the reports that write docs/results/. The runs and their cache stay in REPRO_DIR, so an
# interrupted reproduction resumes and an unchanged build reruns nothing. SWEEP_ARGS goes to every sweep, e.g.
# SWEEP_ARGS="--only seed=0" (a smoke test; then also RESULTS_DIR=/tmp/results) or "--scheduler tcp://HOST:8786".
REPRO_DIR ?= $(BUILD_DIR)/reproduce
RESULTS_DIR ?= $(CURDIR)/docs/results
SWEEP_ARGS ?=
# The runner and the reports import lifelong_nav._core from the devel space, hence its environment.
DEVEL_ENV = . $(BUILD_DIR)/devel/setup.sh &&
SWEEP = $(DEVEL_ENV) $(PY) scripts/sweep --build-dir $(BUILD_DIR) --cache $(REPRO_DIR)/cache --nice 10 $(SWEEP_ARGS)

.PHONY: reproduce-dqn reproduce-transfer
reproduce: reproduce-dqn reproduce-transfer

reproduce-dqn: build
	$(SWEEP) tools/reproduce/dqn.yaml --out $(REPRO_DIR)/dqn
	$(DEVEL_ENV) $(PY) tools/reproduce/report.py --runs $(REPRO_DIR)/dqn/runs --maps maps --out $(RESULTS_DIR)

reproduce-transfer: build
	$(SWEEP) tools/reproduce/transfer_house.yaml --out $(REPRO_DIR)/transfer_house
	$(DEVEL_ENV) $(PY) tools/reproduce/transfer_house.py --results $(REPRO_DIR)/transfer_house --out $(RESULTS_DIR)/transfer
	$(SWEEP) tools/reproduce/transfer_hospital.yaml --out $(REPRO_DIR)/transfer_hospital
	$(DEVEL_ENV) $(PY) tools/reproduce/transfer_hospital.py --results $(REPRO_DIR)/transfer_hospital --out $(RESULTS_DIR)/transfer
	$(SWEEP) tools/reproduce/transfer_fast.yaml --out $(REPRO_DIR)/transfer_fast
	$(DEVEL_ENV) $(PY) tools/reproduce/transfer_fast.py --results $(REPRO_DIR)/transfer_fast --out $(RESULTS_DIR)/transfer

# rviz under Xvfb beside the stack: docs/img/rviz_house.png (what config/lifelong_nav.rviz shows while driving).
SCREENSHOT_PACKAGES := rviz xvfb x11-apps imagemagick
screenshot: build
	@$(MAKE) --no-print-directory deps APT_PACKAGES="$(SCREENSHOT_PACKAGES)"
	BUILD_DIR=$(BUILD_DIR) bash tools/rviz_screenshot.sh

format:
	find include src test bench -name '*.cpp' -o -name '*.h' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR)
