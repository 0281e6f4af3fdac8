# E2-VINS: the two commands are `make demo` and `make test`; see README.md.
SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c
# Debian's python3 and ROS tools first: another python3 may sit ahead on PATH.
export PATH := /usr/bin:/bin:/usr/sbin:/sbin:$(PATH)

REPO := $(abspath .)
BUILD_DIR ?= $(REPO)/build
VENV := $(REPO)/.venv
JOBS ?= 2
# WERROR=ON: compiler warnings fail the build (CI sets it).
WERROR ?= OFF
CMAKE_FLAGS := -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCATKIN_ENABLE_TESTING=ON \
  -DE2VINS_WERROR=$(WERROR)
DEMO_DIR ?= $(REPO)/demo_output

APT_PACKAGES := build-essential cmake git catkin ros-core-dev libroscpp-dev librosbag-dev libcv-bridge-dev \
  libimage-transport-dev libtf2-ros-dev libsensor-msgs-dev libnav-msgs-dev libvisualization-msgs-dev \
  libtopic-tools-dev ninja-build python3-rosbag python3-roslaunch python3-rostest python3-venv python3-pip rviz \
  python3-sensor-msgs python3-geometry-msgs python3-nav-msgs rosbash \
  libceres-dev libopencv-dev libeigen3-dev libsuitesparse-dev libgtest-dev
PIP_PACKAGES := evo catkin_lint

.PHONY: all deps build test test-unit test-asan bench demo clean

all: build

# Installs only what is missing; silent when everything is there.
deps:
	@missing=$$({ dpkg-query -W -f='$${Package} $${Status}\n' $(APT_PACKAGES) 2>/dev/null || true; } \
	    | awk '$$4 == "installed" {print $$1}' | sort | comm -13 - <(printf '%s\n' $(APT_PACKAGES) | sort)); \
	if [ -n "$$missing" ]; then \
	  echo "deps: installing" $$missing; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq; \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends $$missing >/dev/null; \
	fi
	@if ! $(VENV)/bin/python -c 'import evo, matplotlib, numpy, catkin_lint' 2>/dev/null; then \
	  echo "deps: creating $(VENV) with $(PIP_PACKAGES)"; \
	  /usr/bin/python3 -m venv --system-site-packages $(VENV); \
	  $(VENV)/bin/pip install -q --disable-pip-version-check $(PIP_PACKAGES); \
	fi

# Ninja for a new build folder (an existing one keeps its generator).
build: deps
	@gen=$$( [ -f $(BUILD_DIR)/CMakeCache.txt ] || echo "-G Ninja" ); \
	cmake -S $(REPO) -B $(BUILD_DIR) $$gen $(CMAKE_FLAGS) >$(BUILD_DIR).configure.log 2>&1 \
	  || { cat $(BUILD_DIR).configure.log; exit 1; }
	@cmake --build $(BUILD_DIR) -j$(JOBS) 2>&1 | sed -E '/^\[ *[0-9]+%\] (Building|Linking|Built)/d; /^\[[0-9]+\/[0-9]+\] (Building|Linking|Re-checking|Generating)/d; /^g?make\[[0-9]+\]: (Entering|Leaving) directory/d'
	@echo "build: ok (source $(BUILD_DIR)/devel/setup.bash to use rosrun/roslaunch)"

# Every unit and integration test (JOBS at a time), then one summary line of counts.
test: build
	@cd $(BUILD_DIR) && { ctest -j$(JOBS) --output-on-failure --timeout 900 2>&1 | tee $(BUILD_DIR)/ctest.log; } || true
	@total=$$(sed -nE 's/.*tests failed out of ([0-9]+).*/\1/p' $(BUILD_DIR)/ctest.log | tail -1); \
	failed=$$(sed -nE 's/.* ([0-9]+) tests failed out of.*/\1/p' $(BUILD_DIR)/ctest.log | tail -1); \
	if [ -z "$$total" ]; then echo "tests: ctest did not run"; exit 1; fi; \
	echo "tests: $$((total - failed)) passed, $$failed failed"; \
	[ "$$failed" = 0 ] && [ "$$total" -gt 0 ]

# The fast tests only (ctest label unit: no ROS master, no whole-pipeline run).
test-unit: build
	@cd $(BUILD_DIR) && ctest -j$(JOBS) -L unit --output-on-failure --timeout 300

# ASan + UBSan build in build-asan: unit tests and a short offline run, clean or fail.
# The gtests link the normal build's test objects (see tools/asan/run).
test-asan: build
	@JOBS=$(JOBS) $(REPO)/tools/asan/run --test-objects $(BUILD_DIR) $(REPO)/build-asan

bench: build
	@$(REPO)/tools/bench/run_all $(BUILD_DIR)

demo: build
	@$(REPO)/tools/demo $(BUILD_DIR) $(DEMO_DIR)

clean:
	rm -rf $(BUILD_DIR) $(BUILD_DIR).configure.log
