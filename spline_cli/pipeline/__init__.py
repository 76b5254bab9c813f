"""The conversion as a library call: read, build, sample, write; batches."""
