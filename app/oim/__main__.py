from oim.cli import run

run()
