# BodyGuards: two commands do everything on a fresh Debian 12 or Ubuntu 20.04 + Noetic.
#   make demo   install what is missing, build, run the demo
#   make test   install what is missing, build, run lint and every test
SHELL := /bin/bash
.DEFAULT_GOAL := build

ROOT      := $(CURDIR)
BUILD_DIR := $(ROOT)/build
DEVEL     := $(BUILD_DIR)/devel
VENV      := $(ROOT)/.venv
STAMPS    := $(BUILD_DIR)/stamps
JOBS      ?= $(shell nproc)
# ROS from /opt/ros/noetic where it exists (Ubuntu 20.04); Debian 12 has it in /usr.
ROS_ENV   := $(if $(wildcard /opt/ros/noetic/setup.bash),source /opt/ros/noetic/setup.bash &&,)
PYTHON    := /usr/bin/python3
PY_SITE    = $(shell $(VENV)/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')

.PHONY: build demo test bench lint clean print-setup system venv

system: $(STAMPS)/system
$(STAMPS)/system: tools/system_packages.sh
	@tools/system_packages.sh
	@mkdir -p $(STAMPS) && touch $@

venv: $(STAMPS)/venv
$(STAMPS)/venv: requirements.txt $(STAMPS)/system
	@test -x $(VENV)/bin/python || $(PYTHON) -m venv --system-site-packages $(VENV)
	@echo "venv: installing requirements.txt"
	@$(VENV)/bin/python -m pip install -q --disable-pip-version-check --ignore-installed -r requirements.txt
	@mkdir -p $(STAMPS) && touch $@

$(BUILD_DIR)/CMakeCache.txt: $(STAMPS)/system
	@mkdir -p $(BUILD_DIR)
	@$(ROS_ENV) cmake -S $(ROOT) -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release \
	  -DCATKIN_DEVEL_PREFIX=$(DEVEL) -DPYTHON_EXECUTABLE=$(PYTHON) \
	  -DPython3_EXECUTABLE=$(PYTHON) -DCATKIN_ENABLE_TESTING=ON > $(BUILD_DIR)/configure.log \
	  || { cat $(BUILD_DIR)/configure.log; exit 1; }

build: $(STAMPS)/venv $(BUILD_DIR)/CMakeCache.txt
	@$(ROS_ENV) cmake --build $(BUILD_DIR) -j$(JOBS) -- --no-print-directory
	@$(ROS_ENV) cmake --build $(BUILD_DIR) --target tests -j$(JOBS) -- --no-print-directory
	@echo "$(DEVEL)/lib/python3/dist-packages" > "$(PY_SITE)/bodyguards-devel.pth"
	@printf '#!%s\nimport sys\nfrom bodyguards.cli import main\nsys.exit(main())\n' "$(VENV)/bin/python" > $(VENV)/bin/bodyguards
	@chmod +x $(VENV)/bin/bodyguards
	@echo "build: ok ($(VENV)/bin/bodyguards, setup: $(DEVEL)/setup.bash)"

print-setup:
	@echo $(DEVEL)/setup.bash

demo: build
	$(VENV)/bin/bodyguards run worlds/office.yaml --bag --plot --out results

bench: build
	$(VENV)/bin/bodyguards bench core
	$(VENV)/bin/bodyguards bench sim

lint: build
	@$(VENV)/bin/ruff check src test scripts setup.py
	@$(ROS_ENV) source $(DEVEL)/setup.bash && catkin_lint --quiet -W1 --ignore uninstalled_script $(ROOT)
	@echo "lint: ok"

test: build lint
	@$(ROS_ENV) tools/run_tests.sh $(DEVEL) $(VENV)

clean:
	rm -rf $(BUILD_DIR) results .pytest_cache .ruff_cache .hypothesis
	find src test -name __pycache__ -type d -prune -exec rm -rf {} +
