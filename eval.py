"""Evaluate a trained run; see mjx_assist/evaluate.py. `python eval.py --checkpoint RUN_DIR`."""

from mjx_assist.evaluate import main

if __name__ == "__main__":
    main()
