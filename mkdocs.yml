site_name: trunk-kinematics
site_url: https://trunk-kinematics.github.io/trunk-kinematics/
repo_url: https://github.com/trunk-kinematics/trunk-kinematics
docs_dir: docs
strict: true
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Conventions: conventions.md
  - Kinematics: kinematics.md
  - The paper in the code: paper-map.md
  - Command line: cli.md
  - Rust crate: rust.md
  - Python API: python-api.md
  - Robot files: robot-format.md
  - MuJoCo (MJCF): mjcf.md
  - Whole-body motion: whole-body.md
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
          options:
            show_root_heading: true
            show_root_full_path: false
            show_source: false
            members_order: source
            heading_level: 3
            show_signature_annotations: true
            separate_signature: true
            filters: ["!^_"]
