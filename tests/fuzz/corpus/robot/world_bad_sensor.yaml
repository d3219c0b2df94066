name: bad_sensor
sensors:
  - name: front
    type: laser
    fov: 90
  - name: eye
    type: radar
