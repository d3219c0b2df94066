name: ringy
sonar_ring: {count: 8, centre: [5, 5]}
