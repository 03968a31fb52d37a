"""Allow ``python -m alpha69``."""
from alpha69.cli import main

raise SystemExit(main())
