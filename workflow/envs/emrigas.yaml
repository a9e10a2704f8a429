# Conda environment for `snakemake --sdm conda` users: Python 3.11 plus the same exact pins as
# environment.txt (the README's pip/venv set-up is the tested path; CI does not exercise conda).
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r ../../environment.txt
