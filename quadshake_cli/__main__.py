from quadshake_cli.cli.main import main

main()
