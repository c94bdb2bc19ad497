"""`python -m quadrotor_fmu montecarlo [options]` is `python -m quadrotor_fmu.montecarlo [options]`."""

import sys


def _main() -> int:
    commands = ("montecarlo",)
    if len(sys.argv) < 2 or sys.argv[1] not in commands:
        print(f"usage: python -m quadrotor_fmu {{{','.join(commands)}}} [options]   (--help per command)",
              file=sys.stderr)
        return 2
    from quadrotor_fmu.montecarlo import main

    return main(sys.argv[2:])


if __name__ == "__main__":
    sys.exit(_main())
