"""Paper Figs. 5 and 6: expected posterior entropy per true class for the wide and precise
sensors, and the belief after the first wide reading (15, truth 19). Same output as
examples/information_values.py, under the paper's figure names.

Run: .venv/bin/python examples/paper_fig5_fig6.py
"""

from information_values import main

if __name__ == "__main__":
    main()
