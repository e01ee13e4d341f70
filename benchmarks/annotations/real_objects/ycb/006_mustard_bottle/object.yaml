# Measured on the files (../shared/data/real_objects/README.md): metres.
schema: 1
length_unit: m
