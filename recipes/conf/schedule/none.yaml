# No curriculum: one run of recipes/train_vision.py with the settings as given.
name: none
stages: []
