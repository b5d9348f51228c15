from studio.cli import run

raise SystemExit(run())
