"""Evaluate a trained run; see mjx_assist/evaluation/cli.py. `python eval.py --checkpoint RUN_DIR`."""

from mjx_assist.evaluation.cli import main

if __name__ == "__main__":
    main()
