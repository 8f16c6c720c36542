"""One reader of GLSL for every part of the framework that looks at a shader's text."""
