# Valid in itself; expected.tsv adds hostile command-line arguments.
name: bad
simulation: {duration: 0.01}
