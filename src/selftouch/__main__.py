"""``python -m selftouch``: the ``selftouch`` command."""

from selftouch.cli.app import main

raise SystemExit(main())
