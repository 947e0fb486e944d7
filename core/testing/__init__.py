"""core/testing"""
