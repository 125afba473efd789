# a scenario with nothing in it
