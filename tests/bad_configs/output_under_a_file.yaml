name: bad
simulation: {duration: 0.01}
output: {file: output_under_a_file.yaml/r.h5}
