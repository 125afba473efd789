name: bad
description: 'never closed