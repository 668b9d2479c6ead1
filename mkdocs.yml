site_name: trunk-kinematics
site_url: https://trunk-kinematics.github.io/trunk-kinematics/
repo_url: https://github.com/trunk-kinematics/trunk-kinematics
docs_dir: docs
strict: true
nav:
  - Home: index.md
  - Kinematics: kinematics.md
  - Robot files: robot-format.md
  - Python API: python-api.md
  - Performance: performance.md
  - Experiment: experiment.md
  - Scaling out: scale-out.md
# theme: material   # with `pip install mkdocs-material`; the built-in theme needs nothing more
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
