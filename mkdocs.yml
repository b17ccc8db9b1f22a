# The documentation site: `.venv/bin/mkdocs build --strict` writes it to site/ (the test run
# builds it too, so a broken link or a page missing from the nav fails CI); `mkdocs serve`
# previews it. Everything it needs is in the packages: no fonts or scripts from a CDN.
site_name: MRPoS
site_description: Mixed-reality robot goal poses from pointing and speech
docs_dir: docs
site_dir: site
strict: true
use_directory_urls: false  # the built site's pages open from the file system too
exclude_docs: |
  hooks/
  generated/
theme:
  name: material
  font: false
  features:
    - navigation.sections
    - navigation.top
    - navigation.indexes
    - content.code.copy
  palette:
    - scheme: default
      toggle: { icon: material/weather-night, name: Dark }
    - scheme: slate
      toggle: { icon: material/weather-sunny, name: Light }
# search works when the site is served (mkdocs serve, any web server); Material's offline plugin
# would load a shim from unpkg for file:// pages, and the site loads nothing from outside
plugins:
  - search
hooks:
  - docs/hooks/generated.py
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc: { permalink: true }
  - pymdownx.superfences
  - pymdownx.snippets: { base_path: ["."], check_paths: true }
validation:
  nav: { omitted_files: warn, not_found: warn }
  links: { not_found: warn, anchors: warn, unrecognized_links: warn }
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Concepts: concepts.md
  - Clients:
      - Web page and WebXR: web.md
      - HoloLens 2: hololens.md
  - Robot side: robots.md
  - Deploying: deploying.md
  - Running a study: studies.md
  - API: api.md
  - Speech: speech.md
  - Benchmarks: benchmarks.md
  - Decisions:
      - decisions/index.md
      - decisions/answer-budget.md
      - decisions/beam-widths.md
      - decisions/second-model.md
      - decisions/encoder-window.md
      - decisions/name-judging.md
      - decisions/keyword-veto.md
      - decisions/recognisers-and-noise-suppression.md
      - decisions/uvloop.md
      - decisions/fair-writer-lock.md
      - decisions/data-version.md
      - decisions/request-model.md
  - Architecture: architecture.md
  - Contributing: contributing.md
