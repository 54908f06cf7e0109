"""``python -m selftouch.cli``: the ``selftouch`` command."""

from selftouch.cli.app import main

raise SystemExit(main())
