world:
  collision_objects:
    - id: table
      primitives:
        - type: box
          dimensions: [1.0, 0.5, 0.1]
      primitive_poses:
        - position: [0.5, 0, 0.4]
          orientation: [0, 0, 0, 1]
    - id: can
      pose: {position: {x: 1, y: 0, z: 0}, orientation: {x: 0, y: 0, z: 0, w: 1}}
      primitives:
        - {type: cylinder, dimensions: [0.2, 0.05]}
        - {type: sphere, dimensions: [0.1]}
        - {type: cone, dimensions: [0.1, 0.2]}
      primitive_poses:
        - position: [0, 0, 0.1]
          orientation: [0, 0, 0.7071067811865476, 0.7071067811865476]
        - {position: [0, 0, 0.3]}
        - {position: [0, 0, 0.5]}
