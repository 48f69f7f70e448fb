"""`python -m mbmap` runs the mbmap command line."""
import sys

from mbmap.projects.cli import main

sys.exit(main())
