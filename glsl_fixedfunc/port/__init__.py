"""Porting a legacy OpenGL program: an apitrace trace in, a scene of this project out."""
