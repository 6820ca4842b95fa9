"""Smoothness of a road profile: IRI, MRI/HRI, Ride Number, profilograph, straightedge.

The quarter car is written once (`quartercar`); the public names are re-exported by `roadprofile`.
"""
