# The only commands a newcomer needs. Each target sets the project up first when needed
# (`make setup` is quick when nothing changed).

PYTHON ?= python3
VENV := .venv
ROS2 := $(VENV)/bin/ros2
# Keep DDS discovery on this machine unless told otherwise.
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST
# Extra pytest arguments, e.g. `make test PYTEST_ARGS='-m "not slow"'`.
PYTEST_ARGS ?=
# Extra demo arguments, e.g. `make demo DEMO_ARGS=--foxglove` (see `ros2 run soccer_bringup demo --help`).
DEMO_ARGS ?=
# Minutes the soak runs the realtime graph, e.g. `make soak MINUTES=60`.
MINUTES ?= 10

.PHONY: setup demo test lint bench soak lock clean

setup:
	@$(PYTHON) tools/bootstrap.py

demo: setup
	$(ROS2) run soccer_bringup demo $(DEMO_ARGS)

lint: setup
	$(VENV)/bin/ruff check .

test: lint
	$(VENV)/bin/python -m pytest $(PYTEST_ARGS)

bench: setup
	$(ROS2) run sim_node bench
	$(ROS2) run learner_node bench
	$(ROS2) run soccer_bringup bench
	$(ROS2) run soccer_bringup bag_bench

soak: setup
	$(ROS2) run soccer_bringup soak --minutes $(MINUTES)

lock:
	@$(PYTHON) tools/bootstrap.py --lock

clean:
	rm -rf $(VENV) ros_ws/build ros_ws/install ros_ws/log
