"""rockcut.compare"""
