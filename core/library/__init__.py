"""core/library"""
