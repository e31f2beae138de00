import sys

from dcm_drake.cli import main

sys.exit(main())
