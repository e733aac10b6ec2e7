import sys

from kbs.cli import main

sys.exit(main())
