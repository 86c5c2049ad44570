"""The simulated Robota doll: body, event detectors, demonstrator, noise, world, teacher."""
