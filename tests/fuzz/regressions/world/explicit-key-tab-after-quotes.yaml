? /m'''e.nt:	? i''f'
