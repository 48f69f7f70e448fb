"""`python -m mbmap.projects` runs the mbmap command line."""
import sys

from .cli import main

sys.exit(main())
