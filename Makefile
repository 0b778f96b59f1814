# Quick start: `make demo` compiles the bundled push_box_10kg task and plays it against HRP-4
# and a 10 kg box in MuJoCo (headless); `make test` runs every test.
# Both fetch MuJoCo 3.17.0 into .mujoco/lib first if it is missing. To use a MuJoCo 3.17.0 of
# your own instead, set MUJOCO_DYNAMIC_LINK_DIR to its lib/ folder (absolute path).

CARGO ?= cargo
ifeq ($(strip $(MUJOCO_DYNAMIC_LINK_DIR)),)
MUJOCO := .mujoco/lib/libmujoco.so
else
MUJOCO := $(MUJOCO_DYNAMIC_LINK_DIR)/libmujoco.so
endif

# The ffmpeg `wbc play --record x.mp4` runs: `make tools` puts a static one into .tools/bin
# (from the PyPI wheel imageio-ffmpeg); set WBC_FFMPEG to use another.
WBC_FFMPEG ?= $(CURDIR)/.tools/bin/ffmpeg
export WBC_FFMPEG

.PHONY: demo test lint build mujoco tools clean pictures

demo: $(MUJOCO)
	$(CARGO) build --release --locked
	./target/release/wbc compile tasks/push_box_10kg.toml -o target/push_box_10kg.mcap
	./target/release/wbc inspect target/push_box_10kg.mcap
	./target/release/wbc plot target/push_box_10kg.mcap -o target/push_box_10kg.svg
	./target/release/wbc play target/push_box_10kg.mcap --log target/push_box_10kg.play.mcap
	./target/release/wbc plot target/push_box_10kg.play.mcap -o target/push_box_10kg.play.svg

test: $(MUJOCO) tools
	$(CARGO) test --workspace --release --locked

lint: $(MUJOCO)
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets --locked -- -D warnings
	$(CARGO) check -p wbc-player --no-default-features --locked

# The storyboards in README.md (offscreen rendering: needs EGL, see README).
pictures: build
	./target/release/wbc compile tasks/push_box_10kg.toml -o target/push_box_10kg.mcap
	./target/release/wbc play target/push_box_10kg.mcap --storyboard docs/storyboard_push_box_10kg.png --size 320x240
	./target/release/wbc compile tasks/pull_fridge_door.toml -o target/pull_fridge_door.mcap
	./target/release/wbc play target/pull_fridge_door.mcap --storyboard docs/storyboard_pull_fridge_door.png --size 320x240

build: $(MUJOCO)
	$(CARGO) build --release --locked

mujoco: $(MUJOCO)

# The Python packages and Foxglove's JSON schemas the Foxglove tests and
# examples/read_log.py use, into .tools (scripts/fetch-test-tools.sh).
tools:
	bash scripts/fetch-test-tools.sh

.mujoco/lib/libmujoco.so: scripts/fetch-mujoco.sh
	bash scripts/fetch-mujoco.sh

clean:
	$(CARGO) clean
