import sys

from dm_core.cli import main

sys.exit(main())
