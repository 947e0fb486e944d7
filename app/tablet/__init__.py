"""app/tablet"""
