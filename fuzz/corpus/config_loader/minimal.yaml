motors:
  - {id: 1}
  - {id: 2}
  - {id: 3}
