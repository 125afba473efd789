name: first
simulation: {duration: 0.01}
---
name: second
