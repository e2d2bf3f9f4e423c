# base module (being written)
