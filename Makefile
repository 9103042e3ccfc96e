# The README's two commands: `make demo` and `make test`. Both bootstrap .venv on first use.
VENV ?= .venv
PYTHON ?= python3
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test bench lint clean containers-test

# controllers/ itself: a scheme module added or removed changes the console scripts
$(STAMP): requirements.txt pkm_ros/setup.py pkm_interfaces_py/setup.py pkm_ros/pkm_ros/core/controllers
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r requirements.txt
	# compat: a path entry, so `pkm_ros` is the package (its __init__ runs) even from the repo
	# root, where the pkm_ros/ folder would otherwise shadow it as a namespace package
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation \
		--config-settings editable_mode=compat -e pkm_interfaces_py -e pkm_ros
	touch $(STAMP)

demo: $(STAMP)
	rm -rf runs/demo
	$(BIN)/pkm run planar_p2p_computed_torque --bag runs/demo/bag \
		--plot runs/demo/planar_p2p_computed_torque.png --metrics-json runs/demo/metrics.json

test: $(STAMP)
	$(BIN)/python -m pytest

# The graph in containers (docker/), one per node, against the processes layout. Uses this
# machine's docker and Compose (one line and a failure where there are none); builds the image
# offline from a host wheelhouse (docker/build.sh). PKM_BASE_IMAGE=pkm-base:bookworm where no
# image registry is reachable (docker/debootstrap-base.sh makes it).
PKM_BASE_IMAGE ?= python:3.11-slim-bookworm
PKM_IMAGE ?= pkm:latest
containers-test: $(STAMP)
	docker/check-docker.sh
	PYTHON=$(BIN)/python PKM_BASE_IMAGE=$(PKM_BASE_IMAGE) PKM_IMAGE=$(PKM_IMAGE) docker/build.sh
	PKM_CONTAINERS_TEST=1 PKM_IMAGE=$(PKM_IMAGE) $(BIN)/python -m pytest -p no:cacheprovider \
		tests/containers

bench: $(STAMP)
	$(BIN)/pkm bench --json runs/bench.json

lint: $(STAMP)
	$(BIN)/ruff check pkm_ros pkm_interfaces_py tests scripts examples docker

clean:
	rm -rf $(VENV) runs build install log
