name: bad
simulation: {duration: 0.01}
description: café au lait
