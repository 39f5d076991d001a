"""Plots, tables and animations; reads results, computes nothing new."""
