# msgs module (being written)
