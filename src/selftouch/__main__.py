"""``python -m selftouch``: the ``selftouch`` command."""

from selftouch.cli import main

raise SystemExit(main())
