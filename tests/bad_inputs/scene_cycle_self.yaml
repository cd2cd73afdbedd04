# Scene: its model: is itself
model: scene_cycle_self.yaml
