"""`python -m generator.cli ...` is `vogen ...`."""
from generator.cli.group import main

main()
