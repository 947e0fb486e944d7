"""core/io"""
