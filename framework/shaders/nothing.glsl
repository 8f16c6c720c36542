// Included in place of a file that a program does not need (see standin.frag).
