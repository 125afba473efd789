name: bad
simulation: {duration: 0.01}
output: {file: output_is_the_input.yaml}
