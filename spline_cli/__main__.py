from spline_cli.cli import main

main()
