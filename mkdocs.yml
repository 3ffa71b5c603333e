# The documentation site (docs/site/ and the committed boards and studies under docs/):
#   .venv/bin/mkdocs build --strict   (scripts/test.sh runs it; pins in bindings/requirements-docs.txt)
# --strict turns every warning into an error: a link to a missing page, an anchor that is
# not there (validation below) or a page left out of the navigation fails the build.
site_name: throwlab
site_description: Learning to throw with a one-joint robot arm
docs_dir: docs
site_dir: target/site
# Pages as files (page.html, not page/index.html), so the built site reads from file://.
use_directory_urls: false
# The peers' and the RL board's web pages sit beside their README.md, which MkDocs would also render as that
# folder's index.html: the page stays a committed file (open it from file://), not a site page.
exclude_docs: |
  leaderboard-peers/index.html
  leaderboard-rl/index.html
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
  # No web fonts: the site builds and reads without a network.
  font: false
strict: true
validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
  - pymdownx.superfences
  - pymdownx.highlight
nav:
  - Home: index.md
  - The robot and its physics: site/robot.md
  - The noise floor: site/noise-floor.md
  - The step API: site/step-api.md
  - Learners:
      - Overview: site/learners/index.md
      - Model-based: site/learners/model-based.md
      - Model-free: site/learners/model-free.md
      - Black-box: site/learners/black-box.md
      - Reinforcement learning: site/learners/rl.md
      - Bring your own learner: site/learners/byo.md
  - Reading the leaderboard: site/leaderboard.md
  - Scenarios: site/scenarios.md
  - RL recipes: site/rl-recipes.md
  - Ray: ray.md
  - RLlib: rllib.md
  - Speed: site/speed.md
  - Reproducibility: site/reproducibility.md
  - Committed results:
      - The leaderboard: leaderboard/leaderboard.md
      - The peers' board: leaderboard-peers/README.md
      - The peers' leaderboard: leaderboard-peers/leaderboard.md
      - The torch board: leaderboard-torch/leaderboard.md
      - stable-baselines3 beside the Rust learners: sb3/README.md
      - The stable-baselines3 board: sb3/leaderboard/leaderboard.md
      - The trained RL agents on every scenario: leaderboard-rl/README.md
      - The RL agents' board: leaderboard-rl/leaderboard.md
      - RL learning curves: rl-curves/README.md
